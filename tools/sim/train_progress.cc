#include "tools/sim/train_progress.h"

#include <cstdio>

namespace rls::tools::sim {
namespace {

void format_duration(double seconds, char* out, size_t size) {
  const long long total = static_cast<long long>(seconds);
  if (total >= 3600) {
    std::snprintf(out, size, "%lldh%02lldm", total / 3600, total / 60 % 60);
  } else {
    std::snprintf(out, size, "%lldm%02llds", total / 60, total % 60);
  }
}

}  // namespace

extern "C" void print_progress(void* context, int64_t step_in_epoch) {
  const Progress& p = *static_cast<const Progress*>(context);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - p.started).count();
  const int64_t done = p.agent->counters().env_steps - p.env_steps_at_start;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const int64_t total = p.options->epochs * p.options->protocol.steps_per_epoch;
  const int64_t finished = p.protocol->epoch * p.options->protocol.steps_per_epoch + step_in_epoch;
  char eta[32];
  format_duration(rate > 0 ? static_cast<double>(total - finished) / rate : 0.0, eta, sizeof(eta));
  const models::AgentCounters& c = p.agent->counters();
  std::printf(
      "\r\033[Kepoch %lld/%lld  step %lld/%lld  score %lld  loss %.4f  eps %.3f  "
      "%.0f steps/s  %s left",
      static_cast<long long>(p.protocol->epoch + 1), static_cast<long long>(p.options->epochs),
      static_cast<long long>(step_in_epoch),
      static_cast<long long>(p.options->protocol.steps_per_epoch),
      static_cast<long long>(p.protocol->score),
      c.loss_count > 0 ? c.loss_accumulator / static_cast<double>(c.loss_count) : 0.0,
      static_cast<double>(p.agent->epsilon()), rate, eta);
  std::fflush(stdout);
}

void print_epoch_line(const models::EpochResult& result, const RunOptions& options,
                      double seconds) {
  std::printf(
      "\r\033[Kepoch %lld/%lld  test %s  score %lld  loss %.5f  eps %.3f  target updates "
      "%lld  %.0f steps/s\n",
      static_cast<long long>(result.epoch), static_cast<long long>(options.epochs),
      result.test_success ? "success" : "fail   ", static_cast<long long>(result.score),
      static_cast<double>(result.mean_loss), static_cast<double>(result.epsilon),
      static_cast<long long>(result.target_updates),
      static_cast<double>(options.protocol.steps_per_epoch) / seconds);
  std::fflush(stdout);
}

}  // namespace rls::tools::sim
