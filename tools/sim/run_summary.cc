#include "tools/sim/run_summary.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "kernels/kernel_path.h"
#include "kernels/kernel_table.h"
#include "runtime/host/demo_folder.h"
#include "tools/common/files.h"

namespace rls::tools::sim {

std::string real_text(float value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", static_cast<double>(value));
  for (int digits = 1; digits <= 9; ++digits) {
    char shorter[32];
    std::snprintf(shorter, sizeof(shorter), "%.*g", digits, static_cast<double>(value));
    if (std::strtof(shorter, nullptr) == value) return shorter;
  }
  return text;
}

namespace {

// The text after `"key": ` in a summary, or nullptr when the key is missing.
const char* summary_value(const std::string& json, const char* key) {
  const std::string quoted = std::string("\"") + key + "\": ";
  const size_t at = json.find(quoted);
  return at == std::string::npos ? nullptr : json.c_str() + at + quoted.size();
}

}  // namespace

bool read_summary_potential(const std::string& path, models::PotentialReport* report) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  const char* loss = summary_value(json, "p_final_loss");
  const char* agreement = summary_value(json, "p_teacher_agreement");
  const char* samples = summary_value(json, "p_samples");
  if (loss == nullptr || agreement == nullptr || samples == nullptr) return false;
  char* end = nullptr;
  const float final_loss = std::strtof(loss, &end);
  if (end == loss) return false;
  const float teacher_agreement = std::strtof(agreement, &end);
  if (end == agreement) return false;
  const long sample_count = std::strtol(samples, &end, 10);
  if (end == samples) return false;
  report->final_loss = final_loss;
  report->teacher_agreement = teacher_agreement;
  report->samples = static_cast<int>(sample_count);
  return true;
}

std::string summary_task_fields(const RunOptions& o, bool episode_restarted) {
  return o.task.task->summary(o.task, episode_restarted);
}

std::string summary_resource_fields(const RunOptions& o, size_t planned, size_t high_water,
                                    uint64_t heap_after_startup) {
  std::ostringstream json;
  json << "  \"heap_allocations_after_startup\": " << heap_after_startup << ",\n"
       << "  \"arena_bytes_planned\": " << planned << ",\n"
       << "  \"arena_bytes_high_water\": " << high_water << ",\n"
       << "  \"kernel_path\": \""
       << json_escape(kernels::kernel_path_name(kernels::active_kernel_path())) << "\",\n"
       << "  \"kernel_table\": {";
  kernels::KernelEntryInfo entries[kernels::kKernelEntryCount];
  kernels::kernel_table_entries(kernels::kernel_table(), entries);
  for (int i = 0; i < kernels::kKernelEntryCount; ++i) {
    json << (i == 0 ? "" : ", ") << "\"" << entries[i].name << "\": \"" << entries[i].isa << "\"";
  }
  json << "},\n"
       << "  \"threads\": " << o.threads << ",\n";
  return json.str();
}

bool write_summary(const std::string& path, const RunRecord& run) {
  const RunOptions& o = *run.options;
  const models::AgentConfig& a = o.agent;
  std::ostringstream json;
  json.precision(9);
  json << "{\n";
  json << summary_task_fields(o, run.episode_restarted);
  json << "  \"history\": " << a.history << ",\n"
       << "  \"shaping\": " << (a.shaping ? "true" : "false") << ",\n"
       << "  \"target_update\": \"" << target_update_text(a) << "\",\n"
       << "  \"adaptive_rule\": \"" << models::adaptive_rule_name(a.adaptive_rule) << "\",\n"
       << "  \"adaptive_threshold\": " << real_text(a.adaptive_threshold) << ",\n"
       << "  \"eps_start\": " << real_text(a.epsilon_start) << ",\n"
       << "  \"eps_end\": " << real_text(a.epsilon_end) << ",\n"
       << "  \"eps_decay_steps\": " << a.epsilon_decay_steps << ",\n"
       << "  \"epochs\": " << o.epochs << ",\n"
       << "  \"steps_per_epoch\": " << o.protocol.steps_per_epoch << ",\n"
       << "  \"test_steps\": " << o.protocol.test_steps << ",\n"
       << "  \"seed\": " << a.seed << ",\n"
       << "  \"replay_capacity\": " << a.replay.capacity << ",\n"
       << "  \"replay_start\": " << a.replay_start << ",\n"
       << "  \"train_every\": " << a.train_every << ",\n"
       << "  \"batch\": " << a.batch << ",\n"
       << "  \"gamma\": " << real_text(a.gamma) << ",\n"
       << "  \"optimizer\": \""
       << (a.q_optimizer.kind == models::OptimizerKind::kAdam ? "adam" : "centred-rmsprop")
       << "\",\n"
       << "  \"learning_rate\": " << real_text(a.q_optimizer.learning_rate) << ",\n"
       << "  \"init_q_from_p\": " << (a.init_q_from_p ? "true" : "false") << ",\n"
       << "  \"demo_episodes\": ";
  // A run from recorded demonstrations names the set: its folder, pairs and the two files' CRCs.
  if (o.demos.empty()) {
    json << o.demo_episodes << ",\n";
  } else {
    json << "null,\n"
         << "  \"demos\": \"" << json_escape(o.demos) << "\",\n"
         << "  \"demo_pairs\": " << o.demo_pairs << ",\n"
         << "  \"demo_frames_crc32\": \"" << crc32_text(o.demo_frames_crc32).text << "\",\n"
         << "  \"demo_actions_crc32\": \"" << crc32_text(o.demo_actions_crc32).text << "\",\n";
  }
  json << "  \"epochs_completed\": " << run.protocol.epoch << ",\n"
       << "  \"final_score\": " << run.protocol.score << ",\n"
       << "  \"first_success_epoch\": ";
  if (run.protocol.first_success_epoch < 0) {
    json << "null";
  } else {
    json << run.protocol.first_success_epoch;
  }
  json << ",\n"
       << "  \"env_steps\": " << run.counters->env_steps << ",\n"
       << "  \"grad_steps\": " << run.counters->grad_steps << ",\n"
       << "  \"target_updates\": " << run.counters->target_updates << ",\n"
       << "  \"episodes\": " << run.counters->episodes << ",\n";
  if (run.potential_reported) {
    json << "  \"p_final_loss\": " << real_text(run.potential.final_loss) << ",\n"
         << "  \"p_teacher_agreement\": " << real_text(run.potential.teacher_agreement) << ",\n"
         << "  \"p_samples\": " << run.potential.samples << ",\n";
  }
  json << summary_resource_fields(o, run.planned, run.high_water, run.heap_after_startup)
       << "  \"wall_seconds\": " << run.wall_seconds << ",\n"
       << "  \"resumed\": " << (run.resumed ? "true" : "false") << ",\n"
       << "  \"interrupted\": " << (run.interrupted ? "true" : "false") << "\n"
       << "}\n";
  return write_text_atomically(path, json.str()).ok();
}

}  // namespace rls::tools::sim
