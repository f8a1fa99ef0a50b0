// Writes the generated seed corpora of the fuzz targets from the project's own writers:
//   fuzz_make_seeds DIR   (DIR = tests/fuzz/corpus; see tests/fuzz/CMakeLists.txt)
// Each seed is DIR/<target>/make_seed-<what>; files are replaced, others left alone (the inputs
// the fuzzers found, kept beside the fixes they led to).
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/external_protocol.h"
#include "models/checkpoint.h"
#include "models/export/rlsw_writer.h"
#include "runtime/byte_stream.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "runtime/npy_file.h"
#include "tests/fuzz/checkpoint_fuzz_agent.h"

namespace {

using Bytes = std::vector<uint8_t>;
std::string root;

void fail(const std::string& what) {
  std::fprintf(stderr, "make_seeds: %s\n", what.c_str());
  std::exit(1);
}

void check(const rls::Status& status, const std::string& what) {
  if (!status.ok()) fail(what + ": " + status.message());
}

void put(const std::string& target, const std::string& name, const Bytes& bytes) {
  const std::string dir = root + "/" + target;
  ::mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/make_seed-" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) fail(path);
  std::fclose(f);
}

void put_text(const std::string& target, const std::string& name, const std::string& text) {
  put(target, name, Bytes(text.begin(), text.end()));
}

class VectorSink final : public rls::ByteSink {
 public:
  rls::Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return rls::Status::Ok();
  }
  Bytes bytes_;
};

// np.save's layout for dtype and shape, then `data`.
Bytes npy(const char* descr, std::vector<uint64_t> shape, const Bytes& data) {
  VectorSink sink;
  check(rls::write_npy_header(sink, descr, shape.data(), static_cast<int>(shape.size()), nullptr),
        descr);
  sink.bytes_.insert(sink.bytes_.end(), data.begin(), data.end());
  return sink.bytes_;
}

// A file with the header text as given, for the spellings the writer never uses.
Bytes npy_text(int major, const std::string& text, const Bytes& data) {
  Bytes out = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<uint8_t>(major), 0};
  const uint32_t length = static_cast<uint32_t>(text.size());
  out.push_back(static_cast<uint8_t>(length));
  out.push_back(static_cast<uint8_t>(length >> 8));
  if (major > 1) {
    out.push_back(static_cast<uint8_t>(length >> 16));
    out.push_back(static_cast<uint8_t>(length >> 24));
  }
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

void npy_seeds() {
  put("npy_file", "u1_2x3", npy("|u1", {2, 3}, {0, 1, 2, 253, 254, 255}));
  put("npy_file", "i4_5",
      npy("<i4", {5}, {1, 0, 0, 0, 0xff, 0xff, 0xff, 0xff, 3, 0, 0, 0, 0, 0, 0, 0x80, 7, 0, 0, 0}));
  put("npy_file", "be_i2_3", npy(">i2", {3}, {0, 1, 0xff, 0xfe, 0x7f, 0xff}));
  put("npy_file", "u8_2x2",
      npy("<u8", {2, 2},
          Bytes{1, 0, 0, 0, 0, 0, 0, 0, 2,    0,    0,    0,    0,    0,    0,    0,
                3, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));
  put("npy_file", "i8_scalar", npy("<i8", {}, {0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));
  put("npy_file", "u2_empty", npy("<u2", {0, 4}, {}));
  put("npy_file", "frames_1", npy("|u1", {1, 84, 84}, Bytes(rls::kFrameBytes, 9)));
  put("npy_file", "rank8", npy("|i1", {1, 1, 1, 1, 1, 1, 2, 1}, {0x80, 0x7f}));
  put("npy_file", "v2_double_quotes",
      npy_text(2, "{\"shape\": (2L, 1L), \"descr\": \"<u2\", \"fortran_order\": False}\n",
               {1, 0, 2, 0}));
  put("npy_file", "v3_trailing_comma",
      npy_text(3, "{'descr':'>u4','fortran_order':False,'shape':(1,),}      \n", {0, 0, 1, 0}));
  put("npy_file", "fortran",
      npy_text(1, "{'descr': '|u1', 'fortran_order': True, 'shape': (2,)}", {1, 2}));
  put("npy_file", "f4_refused",
      npy_text(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", {0, 0, 0x80, 0x3f}));
  put("npy_file", "big_shape",
      npy_text(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (2305843009213693951,), }",
               {}));
  put_text("npy_file", "header_text_only",
           "{'descr': '<i4', 'fortran_order': False, 'shape': (3, 4), }");
}

void put_length(Bytes& out, size_t length) {
  const uint32_t n = static_cast<uint32_t>(length);
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<uint8_t>(n >> (8 * i)));
}

// The demo_folder target's layout: flags and action count, frames.npy's length, both files.
Bytes demo_input(uint8_t flags, const Bytes& frames, const Bytes& actions) {
  Bytes out = {flags};
  put_length(out, frames.size());
  out.insert(out.end(), frames.begin(), frames.end());
  out.insert(out.end(), actions.begin(), actions.end());
  return out;
}

// With episode_starts.npy (flag bit 7): the lengths of frames.npy and actions.npy, the three
// files.
Bytes demo_input(uint8_t flags, const Bytes& frames, const Bytes& actions, const Bytes& episodes) {
  Bytes out = {static_cast<uint8_t>(flags | 0x80)};
  put_length(out, frames.size());
  put_length(out, actions.size());
  out.insert(out.end(), frames.begin(), frames.end());
  out.insert(out.end(), actions.begin(), actions.end());
  out.insert(out.end(), episodes.begin(), episodes.end());
  return out;
}

Bytes read_file(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) fail(path);
  Bytes bytes;
  int c = 0;
  while ((c = std::fgetc(f)) != EOF)
    bytes.push_back(static_cast<uint8_t>(c));
  std::fclose(f);
  return bytes;
}

void demo_seeds() {
  // Through write_demo_folder itself, into a scratch folder.
  char pattern[] = "/tmp/rls_make_seeds_XXXXXX";
  if (::mkdtemp(pattern) == nullptr) fail("mkdtemp");
  const std::string dir = pattern;
  Bytes frames(2 * rls::kFrameBytes, 0);
  for (int i = 0; i < rls::kFrameBytes; ++i)
    frames[i] = static_cast<uint8_t>(i % 251);
  const int32_t actions[2] = {3, 0};
  check(rls::write_demo_folder(dir.c_str(), frames.data(), actions, 1, nullptr), "demo folder");
  const Bytes one_frames = read_file(dir + "/frames.npy");
  const Bytes one_actions = read_file(dir + "/actions.npy");
  ::unlink((dir + "/frames.npy").c_str());
  ::unlink((dir + "/actions.npy").c_str());
  const uint8_t two_starts[2] = {1, 1};  // two episodes of one pair each
  check(rls::write_demo_folder(dir.c_str(), frames.data(), actions, 2, two_starts), "demo folder");
  const Bytes two_frames = read_file(dir + "/frames.npy");
  const Bytes two_actions = read_file(dir + "/actions.npy");
  const Bytes two_episodes = read_file(dir + "/episode_starts.npy");
  ::unlink((dir + "/frames.npy").c_str());
  ::unlink((dir + "/actions.npy").c_str());
  ::unlink((dir + "/episode_starts.npy").c_str());
  ::rmdir(dir.c_str());

  put("demo_folder", "one_pair_4_actions", demo_input(3, one_frames, one_actions));
  put("demo_folder", "two_pairs_4_actions_slash", demo_input(0x43, two_frames, two_actions));
  put("demo_folder", "action_out_of_range", demo_input(2, one_frames, one_actions));
  put("demo_folder", "u1_actions", demo_input(4, one_frames, npy("|u1", {1}, {4})));
  put("demo_folder", "be_i8_actions",
      demo_input(15, one_frames, npy(">i8", {1}, {0, 0, 0, 0, 0, 0, 0, 15})));
  put("demo_folder", "count_mismatch", demo_input(3, one_frames, two_actions));
  put("demo_folder", "no_actions_file", demo_input(0x23, one_frames, {}));
  put("demo_folder", "frames_not_84",
      demo_input(3, npy("|u1", {1, 2, 2}, {1, 2, 3, 4}), one_actions));
  put("demo_folder", "two_episodes", demo_input(3, two_frames, two_actions, two_episodes));
  put("demo_folder", "one_episode_slash",
      demo_input(0x43, two_frames, two_actions, npy("<i4", {1}, {0, 0, 0, 0})));
  put("demo_folder", "episodes_u1",
      demo_input(3, two_frames, two_actions, npy("|u1", {2}, {0, 1})));
  put("demo_folder", "episodes_be_i8_past_end",
      demo_input(3, two_frames, two_actions,
                 npy(">i8", {2}, {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2})));
  put("demo_folder", "episodes_not_increasing",
      demo_input(3, two_frames, two_actions, npy("|u1", {2}, {0, 0})));
  put("demo_folder", "episodes_first_not_0",
      demo_input(3, two_frames, two_actions, npy("<i2", {1}, {1, 0})));
  put("demo_folder", "episodes_rank2",
      demo_input(3, two_frames, two_actions, npy("|u1", {1, 1}, {0})));
  put("demo_folder", "episodes_none", demo_input(3, two_frames, two_actions, npy("|u1", {0}, {})));
  put("demo_folder", "episodes_too_many",
      demo_input(3, one_frames, one_actions, npy("|u1", {2}, {0, 1})));
  put("demo_folder", "episodes_f4",
      demo_input(
          3, two_frames, two_actions,
          npy_text(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", {0, 0, 0, 0})));
  put("demo_folder", "episodes_empty_file", demo_input(3, two_frames, two_actions, {}));
  put("demo_folder", "episodes_without_actions", demo_input(0x23, two_frames, {}, two_episodes));
}

void weight_seeds() {
  std::vector<float> w1(4 * 2 * 2 * 3), b1(4), w2(5 * 7);
  for (size_t i = 0; i < w1.size(); ++i)
    w1[i] = 0.01f * static_cast<float>(i) - 0.2f;
  for (size_t i = 0; i < b1.size(); ++i)
    b1[i] = 0.1f;
  for (size_t i = 0; i < w2.size(); ++i)
    w2[i] = 0.5f - 0.03f * static_cast<float>(i);
  const rls::models::RlswTensorInput tensors[] = {
      {"conv1.weight", 4, {4, 2, 2, 3}, w1.data(), true},
      {"conv1.bias", 1, {4, 0, 0, 0}, b1.data(), false},
      {"out.weight", 2, {5, 7, 0, 0}, w2.data(), true},
  };
  for (rls::WeightDtype dtype : {rls::WeightDtype::kF32, rls::WeightDtype::kS8}) {
    const std::string tag = dtype == rls::WeightDtype::kF32 ? "f32" : "int8";
    Bytes bytes;
    check(rls::models::build_rlsw_tensors(rls::WeightArch::kNatureDqn84, dtype, 5, tensors, 3,
                                          &bytes),
          "rlsw " + tag);
    put("weight_file", "three_tensors_" + tag, bytes);
    check(rls::models::build_rlsw_tensors(rls::WeightArch::kNatureDqn84, dtype, 1, tensors + 2, 1,
                                          &bytes),
          "rlsw " + tag);
    put("weight_file", "one_weight_" + tag, bytes);
  }
}

// A save of the fuzz target's agent with its float blocks cut out.
Bytes checkpoint_bytes(const rls::fuzz::CheckpointRig& rig, const rls::models::ProtocolState& p) {
  VectorSink sink;
  check(rls::models::save_checkpoint(rig.agent, p, rls::fuzz::kCheckpointTaskFields,
                                     rls::fuzz::kCheckpointTaskFieldCount, sink),
        "checkpoint");
  Bytes& b = sink.bytes_;
  b.erase(b.begin() + static_cast<std::ptrdiff_t>(rig.bulk_offset),
          b.begin() + static_cast<std::ptrdiff_t>(rig.bulk_offset + rig.bulk_bytes));
  return b;
}

void checkpoint_seeds() {
  rls::fuzz::CheckpointRig rig;
  rls::models::ProtocolState protocol;
  put("checkpoint", "fresh", checkpoint_bytes(rig, protocol));

  // Two frames, three transitions, the agent standing on the second frame mid-epoch.
  rls::models::Replay& replay = rig.agent.replay();
  std::vector<uint8_t> frame(rls::kFrameBytes);
  uint32_t slots[2];
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < rls::kFrameBytes; ++i)
      frame[i] = static_cast<uint8_t>((i % 84 == 10 * f + 20) ? 255 : 0);
    bool is_new = false;
    check(replay.acquire_frame(frame.data(), &slots[f], &is_new), "frame");
    replay.set_potential(slots[f], 0.25f * static_cast<float>(f + 1));
  }
  replay.add(slots[0], 1, 0.0f, false, slots[1]);
  replay.add(slots[1], 4, 1.0f, true, slots[0]);
  replay.add(slots[0], 2, -1.0f, false, slots[1]);
  replay.release_frame(slots[0]);
  rig.agent.set_current_slot(slots[1]);
  rig.agent.counters().env_steps = 3;
  rig.agent.counters().grad_steps = 1;
  rig.agent.counters().episodes = 1;
  rig.agent.counters().loss_count = 1;
  rig.agent.counters().loss_accumulator = 0.5;
  rig.agent.q_optimizer().set_step_count(1);
  protocol.epoch = 2;
  protocol.score = 1;
  protocol.first_success_epoch = 2;
  protocol.step_in_epoch = 3;
  protocol.env_state = 7;
  put("checkpoint", "two_frames", checkpoint_bytes(rig, protocol));
  // Full ring: the oldest transitions overwritten.
  for (int i = 0; i < 7; ++i)
    replay.add(slots[i % 2], i % 5, 0.0f, i == 6, slots[(i + 1) % 2]);
  protocol.step_in_epoch = 0;
  put("checkpoint", "full_ring", checkpoint_bytes(rig, protocol));
}

void map_seeds() {
  size_t count = 0;
  const rls::BuiltinMap* maps = rls::builtin_maps(&count);
  for (size_t i = 0; i < count; ++i)
    put_text("nav_map", std::string("builtin_") + maps[i].name, maps[i].text);
  put_text("nav_map", "headings_crlf", "####\r\n#>G#\r\n####\r\n\r\n");
  put_text("nav_map", "open_2x2", "vG\n..\n");
  put_text("nav_map", "west_trailing_blank", "#.#\n<.G\n#.#\n\n\n");
  put_text("nav_map", "unreachable", "S#G\n.#.\n");
  put_text("nav_map", "ragged", "S.G\n..\n");
}

void flag_seeds() {
  // Real command lines (README.md, scripts/), without their paths: the target skips any '/'.
  const char* const lines[][16] = {
      {"--grid", "5", "--out", "runs"},
      {"--grid=15", "--epochs", "40", "--steps-per-epoch", "2500", "--threads", "2", "--quiet"},
      {"--task", "maze", "--map", "rooms5", "--out", "maze-run"},
      {"--task=first-person", "--map=small.map", "--wall-tags", "off", "--shaping", "off"},
      {"--grid", "5", "--demos", "demos", "--out", "mine"},
      {"--grid", "5", "--demos", "demos", "--demos-pairs", "2", "--demos-crc32",
       "1a2b3c4d,5e6f7a8b", "--resume"},
      {"--target-update", "500", "--optimizer", "adam", "--lr", "1e-4", "--seed", "3"},
      {"--target-update=adaptive", "--adaptive-rule", "mean", "--adaptive-threshold", "0.05",
       "--eps-start", "1", "--eps-end", "0.05", "--eps-decay-steps", "5000"},
      {"--replay-capacity", "20000", "--replay-start", "64", "--batch", "32", "--gamma", "0.9",
       "--train-every", "4", "--kernels", "scalar"},
      {"--init-q-from-p", "on", "--demo-episodes", "10", "--p-epochs", "20", "--test-steps", "100"},
      {"--task", "maze", "--map", "example", "--map-crc32", "00000000"},
      {"--task", "first-person", "--map", "rooms3", "--views-crc32", "deadbeef"},
      {"--resume-or-start", "--out", "x", "--help"},
  };
  int index = 0;
  for (const auto& line : lines) {
    std::string input;
    for (const char* arg : line) {
      if (arg == nullptr) break;
      if (!input.empty()) input.push_back('\0');
      input += arg;
    }
    put_text("run_flags", "line_" + std::to_string(index++), input);
  }
}

// What a program writes to rlshape: a hello, then replies (env/external_protocol.h).
void protocol_seeds() {
  namespace ex = rls::external;
  ex::Hello hello;
  hello.actions = 4;
  hello.flags = ex::kHasTeacher | ex::kCanSaveState;
  hello.state_bytes = 8;
  hello.states = 25;
  hello.teacher_steps = 7;
  Bytes frame(rls::kFrameBytes);
  for (size_t i = 0; i < frame.size(); ++i)
    frame[i] = static_cast<uint8_t>(i * 7);
  auto append = [](Bytes& out, const uint8_t* bytes, size_t size) {
    out.insert(out.end(), bytes, bytes + size);
  };
  Bytes reply(ex::kStepReplyBytes);
  Bytes session;
  append(session, reply.data(), ex::write_hello(hello, reply.data()));
  append(session, reply.data(), ex::write_reset_reply(frame.data(), reply.data()));
  append(session, reply.data(), ex::write_step_reply(-1.0f, false, frame.data(), reply.data()));
  append(session, reply.data(), ex::write_teacher_reply(2, reply.data()));
  size_t length = ex::write_head(ex::Kind::kSave, reply.data());
  for (int i = 0; i < 8; ++i)
    reply[length++] = static_cast<uint8_t>(i);
  append(session, reply.data(), length);
  append(session, reply.data(), ex::write_head(ex::Kind::kRestore, reply.data()));
  append(session, reply.data(), ex::write_step_reply(1.0f, true, frame.data(), reply.data()));
  append(session, reply.data(), ex::write_error_reply("action 9 outside 0..3", reply.data()));
  put("external_protocol", "session", session);

  ex::Hello plain;
  plain.actions = 3;
  Bytes bare;
  append(bare, reply.data(), ex::write_hello(plain, reply.data()));
  append(bare, reply.data(), ex::write_teacher_reply(-1, reply.data()));
  append(bare, reply.data(),
         ex::write_step_reply(std::nanf(""), false, frame.data(), reply.data()));
  put("external_protocol", "no_capabilities", bare);

  Bytes wrong(session.begin(), session.begin() + ex::kHelloReplyBytes);
  wrong[16] = 64;  // width 64
  put("external_protocol", "frame_64", wrong);
  put_text("external_protocol", "text", "hello, I am not an rlshape simulator, sorry about that\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) fail("usage: fuzz_make_seeds CORPUS_DIR");
  root = argv[1];
  npy_seeds();
  demo_seeds();
  weight_seeds();
  checkpoint_seeds();
  map_seeds();
  flag_seeds();
  protocol_seeds();
  return 0;
}
