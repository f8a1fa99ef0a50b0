// BlockList: the named blocks one object takes from the arena, listed once. The object's plan()
// adds the list to a Plan and its bind() carves the same list from an Arena, block after block in
// the same order, so that what is planned is what is carved (the same names, sizes and
// alignments) and the arena's high-water mark after binding is the plan's total. An object fills
// the list in one function that both plan() and bind() call; nothing else may name a block.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

class BlockList {
 public:
  static constexpr int kMaxBlocks = 24;

  // Blocks are named "<prefix>.<name>", or `name` alone when prefix is null. The prefix and the
  // names must outlive the list (string literals, or the caller's prefix).
  explicit BlockList(const char* prefix = nullptr) : prefix_(prefix) {}

  // `count` elements of `element_bytes` bytes each (sizeof(T) unless given); bind() stores the
  // block's address in *target.
  template <typename T>
  void add(const char* name, size_t count, T** target, size_t element_bytes = sizeof(T),
           size_t alignment = Arena::kDefaultAlignment) {
    add_block(name, count, element_bytes, alignment, target, &store<T>);
  }
  // `bytes` untyped bytes (a kernel scratch), address stored in *target.
  void add_bytes(const char* name, size_t bytes, void** target,
                 size_t alignment = Arena::kDefaultAlignment) {
    add_block(name, bytes, 1, alignment, target, &store<void>);
  }

  // Blocks added from now on live in `phases` (a Plan::set_phases mask); 0, the default: in the
  // phases the plan has set when the list is planned. Only plan() reads it: a bind carves in
  // order, and an arena following a layout puts each block where the plan did.
  void set_phases(uint32_t phases) { phases_ = phases; }

  // Adds every block to `plan`. A list that outgrew kMaxBlocks fails the plan, naming the list.
  void plan(Plan& plan) const;
  // Carves every block from `arena`, in order, and stores each address. The first failure is
  // returned; the targets before it stay carved, the failed one is null.
  Status bind(Arena& arena) const;

  int size() const { return count_; }

 private:
  using Store = void (*)(void* target, void* address);
  struct Block {
    const char* name;
    size_t count;
    size_t element_bytes;
    size_t alignment;
    void* target;     // the T** given to add()
    Store store;      // writes an address into *target as the T* it is
    uint32_t phases;  // 0: the plan's
  };

  template <typename T>
  static void store(void* target, void* address) {
    *static_cast<T**>(target) = static_cast<T*>(address);
  }
  void add_block(const char* name, size_t count, size_t element_bytes, size_t alignment,
                 void* target, Store writer);
  void full_name(const char* name, char (&out)[sizeof(PlanBlock::name)]) const;

  const char* prefix_;
  Block blocks_[kMaxBlocks] = {};
  int count_ = 0;
  uint32_t phases_ = 0;
  bool overflowed_ = false;
};

}  // namespace rls
