// rlshape-export: a training run's Q or P as a flat weight file (rlsw, f32 or int8) or as
// safetensors; `inspect` prints a file's header and tensor table, `verify` checks everything the
// firmware's loader checks, `emit-c` turns a file into a source that places it in flash.
// Exit codes: 0 success, 1 a file is bad or unreadable (one line on stderr saying why), 2 bad
// usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/host/demo_folder.h"
#include "runtime/weight_file.h"
#include "tools/common/algo_options.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/kernel_choice.h"
#include "tools/common/run_loader.h"
#include "tools/common/task_stacks.h"

namespace rls::tools::exporter {
namespace {

constexpr const char* kUsage =
    "rlshape-export --from RUN_DIR --net q|p|pi [--dtype f32|int8] [--format rlsw|safetensors] "
    "--out FILE [--rounding calibrated|nearest] [--calibration-states N] [--emit-c SRC] "
    "[--symbol NAME] [--kernels avx512|avx2|scalar|neon]\n"
    "       rlshape-export inspect FILE\n"
    "       rlshape-export verify FILE\n"
    "       rlshape-export emit-c FILE --out SRC [--symbol NAME]";

int fail(const char* command, const std::string& message, int code) {
  std::fprintf(stderr, "%s: %s\n", command, message.c_str());
  return code;
}

// The C identifier rule, so a bad --symbol is a usage error here, not a compile error later.
bool valid_symbol(const std::string& s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  for (char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The format an --out file's extension names (.safetensors or .rlsw, any case), or "" for any
// other name.
std::string format_of_extension(const std::string& path) {
  std::string lower = path;
  for (char& c : lower)
    c = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  if (ends_with(lower, ".safetensors")) return "safetensors";
  if (ends_with(lower, ".rlsw")) return "rlsw";
  return "";
}

Status emit_source(const std::vector<uint8_t>& bytes, const std::string& weights_path,
                   const std::string& source_path, const std::string& symbol) {
  std::string text;
  if (ends_with(source_path, ".S") || ends_with(source_path, ".s")) {
    // .incbin reads the weight file at assembly time: give it an absolute path.
    char resolved[4096];
    const std::string path = ::realpath(weights_path.c_str(), resolved) ? resolved : weights_path;
    text = models::emit_asm_source(path, symbol);
  } else {
    text = models::emit_c_source(bytes, symbol);
  }
  return tools::write_text_atomically(source_path, text);
}

// Opens and fully validates a file held in `bytes` (format and network).
Status open_and_check(const std::vector<uint8_t>& bytes, WeightFile* file) {
  RLS_RETURN_IF_ERROR(WeightFile::open(bytes.data(), bytes.size(), file));
  return models::InferenceNetwork::check(*file);
}

int inspect_main(int argc, char** argv, bool verify_only) {
  const char* command = verify_only ? "rlshape-export verify" : "rlshape-export inspect";
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: %s FILE\n", command);
    return 0;
  }
  if (argc != 2) return fail(command, "expected one FILE argument", 2);
  std::vector<uint8_t> bytes;
  std::string error;
  if (!tools::read_whole_file(argv[1], &bytes, &error)) return fail(command, error, 1);
  WeightFile file;
  Status status = WeightFile::open(bytes.data(), bytes.size(), &file);
  if (status.ok()) status = models::InferenceNetwork::check(file);
  if (!status.ok()) return fail(command, std::string(argv[1]) + ": " + status.message(), 1);
  const WeightHeader& h = file.header();
  if (verify_only) {
    // One-frame files say what they always said; K > 1 names the history.
    const std::string history =
        h.history > 1 ? ", " + std::to_string(h.history) + " frames of history" : "";
    std::printf("%s: ok (rlsw v%u, %s, %u actions%s, %u tensors, %llu B, CRC %08x)\n", argv[1],
                h.version, weight_dtype_name(h.dtype), h.actions, history.c_str(), h.tensor_count,
                static_cast<unsigned long long>(h.total_bytes), h.payload_crc);
    return 0;
  }
  std::printf("file          %s\n", argv[1]);
  std::printf("format        rlsw version %u, header %u B, table entries %u B\n", h.version,
              h.header_bytes, h.entry_bytes);
  std::printf("architecture  %u (nature-dqn-84x84x%u)\n", static_cast<unsigned>(h.arch), h.history);
  std::printf("history       %u frame%s (conv1's input channels, oldest first)\n", h.history,
              h.history == 1 ? "" : "s");
  std::printf("dtype         %s\n", weight_dtype_name(h.dtype));
  std::printf("actions       %u\n", h.actions);
  std::printf("tensors       %u, data from byte %u\n", h.tensor_count, h.data_offset);
  std::printf("size          %llu B\n", static_cast<unsigned long long>(h.total_bytes));
  std::printf("header CRC32  %08x\npayload CRC32 %08x\n\n", h.header_crc, h.payload_crc);
  std::printf("%-2s %-14s %-5s %-16s %10s %10s %10s\n", "#", "name", "dtype", "shape", "offset",
              "bytes", "scales@");
  for (int i = 0; i < file.tensor_count(); ++i) {
    const WeightTensor& t = file.tensor(i);
    std::string shape;
    for (int d = 0; d < t.rank; ++d)
      shape += (d ? "x" : "") + std::to_string(t.shape[d]);
    char scales[32] = "-";
    if (t.dtype == WeightDtype::kS8) {
      float lo = t.scales[0], hi = t.scales[0];
      for (uint32_t r = 1; r < t.scale_count; ++r) {
        lo = t.scales[r] < lo ? t.scales[r] : lo;
        hi = t.scales[r] > hi ? t.scales[r] : hi;
      }
      std::snprintf(scales, sizeof(scales), "%u", t.scales_offset);
      std::printf("%-2d %-14s %-5s %-16s %10u %10u %10s  %u scales %.3g..%.3g\n", i, t.name,
                  weight_dtype_name(t.dtype), shape.c_str(), t.offset, t.bytes, scales,
                  t.scale_count, static_cast<double>(lo), static_cast<double>(hi));
    } else {
      std::printf("%-2d %-14s %-5s %-16s %10u %10u %10s\n", i, t.name, weight_dtype_name(t.dtype),
                  shape.c_str(), t.offset, t.bytes, scales);
    }
  }
  return 0;
}

int emit_c_main(int argc, char** argv) {
  const char* command = "rlshape-export emit-c";
  if (argc < 2 || argv[1][0] == '-') {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
      std::printf(
          "usage: rlshape-export emit-c FILE --out SRC [--symbol NAME]\n"
          "  SRC ending in .S or .s: assembler with .incbin; otherwise C/C++ source\n");
      return 0;
    }
    return fail(command, "expected FILE then --out SRC", 2);
  }
  const std::string input = argv[1];
  tools::Flags flags(command, {{"out", "SRC", "source to write (.c/.cc, or .S for .incbin)"},
                               {"symbol", "NAME", "array name (default rls_weights)"}});
  if (!flags.parse(argc - 1, argv + 1)) return 2;
  if (!flags.has("out")) return fail(command, "--out SRC is required", 2);
  const std::string symbol = flags.text("symbol", "rls_weights");
  if (!valid_symbol(symbol))
    return fail(command, "--symbol '" + symbol + "' is not a C identifier", 2);
  std::vector<uint8_t> bytes;
  std::string error;
  if (!tools::read_whole_file(input, &bytes, &error)) return fail(command, error, 1);
  WeightFile file;
  Status status = open_and_check(bytes, &file);
  if (!status.ok()) return fail(command, input + ": " + status.message(), 1);
  status = emit_source(bytes, input, flags.text("out", ""), symbol);
  if (!status.ok()) return fail(command, status.message(), 1);
  std::printf("wrote %s (%s, %zu B of weights)\n", flags.text("out", "").c_str(), symbol.c_str(),
              bytes.size());
  return 0;
}

// A step's answer when the export goes on; any other is the exit code export_main returns.
constexpr int kGoOn = -1;

// What an export was asked for, settled from its flags.
struct ExportRequest {
  std::string from;
  std::string net;
  std::string dtype;
  std::string format;
  // Where the format came from, for the errors it causes ("" when --format gave it).
  std::string format_source;
  std::string rounding;
  int64_t calibration_states = 0;
  std::string out;
  bool emit_c = false;
  std::string emit_c_path;
  std::string symbol;
};

tools::Flags export_flags(const char* command) {
  return tools::Flags(
      command, {
                   {"from", "RUN_DIR", "training run (rlshape-sim train --out)"},
                   {"net", "q|p|pi",
                    "which network: Q (online; DQN runs), P (potential) or pi (an --algo a2c "
                    "or a3c run's policy: the trunk and the logits)"},
                   {"dtype", "f32|int8", "weights dtype of an rlsw file (default f32)"},
                   {"format", "rlsw|safetensors",
                    "file format (default: the --out extension's, .safetensors or .rlsw; "
                    "rlsw for any other name)"},
                   {"rounding", "calibrated|nearest",
                    "int8: rounding calibrated on the run's task states (default) or plain "
                    "round-to-nearest"},
                   {"calibration-states", "N",
                    "int8 calibrated: N evenly spaced states of the task (default all, at "
                    "most 1,024); for a run with --history K > 1, whose inputs are stacks "
                    "of K frames, the stacks of the teacher's route and of a random walk "
                    "of N steps (default the state count, at most 1,024); for a task whose "
                    "states cannot be chosen (--task external), the frames of those walks "
                    "through the program"},
                   {"out", "FILE", "file to write (atomically)"},
                   {"emit-c", "SRC", "also write a C/C++ (or .S) source of the file"},
                   {"symbol", "NAME", "array name for --emit-c (default rls_weights)"},
                   {"kernels", tools::kKernelChoices,
                    "kernel path of the int8 calibration (default: the best this CPU has, "
                    "or RLS_KERNELS)"},
               });
}

// The extension names the format when --format does not, and must agree with it when it does.
int settle_format(const char* command, const tools::Flags& flags, ExportRequest* r) {
  const std::string extension_format = format_of_extension(r->out);
  if (!flags.has("format") && !extension_format.empty()) {
    r->format = extension_format;
  } else if (!extension_format.empty() && extension_format != r->format) {
    return fail(command,
                "--format " + r->format + " does not match --out " + r->out +
                    ": its extension names " + extension_format,
                2);
  }
  r->format_source =
      flags.has("format") ? "" : " (the extension of --out " + r->out + " names safetensors)";
  if (r->format == "safetensors" && r->dtype != "f32") {
    return fail(command,
                "--dtype int8 needs --format rlsw (safetensors export is f32)" + r->format_source,
                2);
  }
  return kGoOn;
}

// The int8 rounding options, and the options that need another format or dtype.
int check_options(const char* command, const tools::Flags& flags, ExportRequest* r) {
  if (!flags.choice("rounding", {"calibrated", "nearest"}, "calibrated", &r->rounding)) return 2;
  if (!flags.integer("calibration-states", 1, 1000000, 0, &r->calibration_states)) return 2;
  if (r->dtype != "int8" && (flags.has("rounding") || flags.has("calibration-states"))) {
    return fail(command, "--rounding and --calibration-states need --dtype int8", 2);
  }
  if (r->rounding == "nearest" && flags.has("calibration-states")) {
    return fail(command, "--calibration-states needs --rounding calibrated", 2);
  }
  if (r->format == "safetensors" && flags.has("emit-c")) {
    return fail(command, "--emit-c needs --format rlsw" + r->format_source, 2);
  }
  r->symbol = flags.text("symbol", "rls_weights");
  if (!valid_symbol(r->symbol)) {
    return fail(command, "--symbol '" + r->symbol + "' is not a C identifier", 2);
  }
  r->emit_c = flags.has("emit-c");
  r->emit_c_path = flags.text("emit-c", "");
  return kGoOn;
}

// The flags read and checked, in the order their errors are reported; 0 after --help.
int read_request(const char* command, int argc, char** argv, ExportRequest* r) {
  tools::Flags flags = export_flags(command);
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage,
                     "Exports a training run's network as an rlsw weight file (docs/FORMAT.md) or "
                     "safetensors; inspect/verify/emit-c work on rlsw files.");
    return 0;
  }
  const std::string kernels = flags.text("kernels", "");
  if (!tools::apply_kernel_choice(command, flags.has("kernels") ? kernels.c_str() : nullptr)) {
    return 2;
  }
  if (!flags.has("from")) return fail(command, "--from RUN_DIR is required", 2);
  if (!flags.has("net")) return fail(command, "--net q|p|pi is required", 2);
  if (!flags.has("out")) return fail(command, "--out FILE is required", 2);
  if (!flags.choice("net", {"q", "p", "pi"}, "q", &r->net)) return 2;
  if (!flags.choice("dtype", {"f32", "int8"}, "f32", &r->dtype)) return 2;
  if (!flags.choice("format", {"rlsw", "safetensors"}, "rlsw", &r->format)) return 2;
  r->from = flags.text("from", "");
  r->out = flags.text("out", "");
  const int code = settle_format(command, flags, r);
  if (code != kGoOn) return code;
  return check_options(command, flags, r);
}

// An rlsw file: f32, int8 rounded to nearest, or int8 calibrated on the run's task states (at
// K > 1 on the stacks of walks, tools/common/task_stacks.h), with a note of how close it stays to
// f32 there. Every one of the run's history.
Status build_rlsw_bytes(const ExportRequest& r, const LoadedRun& run,
                        const std::vector<float>& parameters, std::vector<uint8_t>* bytes,
                        std::string* calibration_note) {
  Status status;
  if (r.dtype == "int8" && r.rounding == "calibrated") {
    models::CalibrationReport report;
    std::string inputs;
    status =
        build_rlsw_calibrated_for_history(parameters.data(), run.actions, run.history, run.task,
                                          r.calibration_states, bytes, &report, &inputs);
    if (status.ok()) {
      char note[256];
      std::snprintf(note, sizeof(note),
                    "; calibrated on %s, max |Q_int8 - Q_f32| on them %.5f (nearest rounding "
                    "%.5f)",
                    inputs.c_str(), report.max_q_error_calibrated, report.max_q_error_plain);
      *calibration_note = note;
    }
  } else {
    status = models::build_rlsw(parameters.data(), run.actions, run.history,
                                r.dtype == "int8" ? WeightDtype::kS8 : WeightDtype::kF32, bytes);
  }
  // Never ship a file the loader would refuse.
  WeightFile check;
  if (status.ok()) status = open_and_check(*bytes, &check);
  return status;
}

// A safetensors file, its metadata naming the network and the task it was trained on.
Status build_safetensors_bytes(const ExportRequest& r, const LoadedRun& run,
                               const std::vector<float>& parameters, std::vector<uint8_t>* bytes) {
  std::vector<std::pair<std::string, std::string>> metadata = {{"format", "pt"},
                                                               {"network", r.net}};
  for (const auto& field : run.task.task->metadata(run.task))
    metadata.push_back(field);
  // Only beyond one frame, so a one-frame run's file keeps its bytes; absent means 1.
  if (run.history > 1) metadata.emplace_back("history", std::to_string(run.history));
  metadata.emplace_back("producer", "rlshape-export");
  return models::build_safetensors(parameters.data(), run.actions, run.history, metadata, bytes);
}

// The file, then the source of --emit-c.
Status write_export(const ExportRequest& r, const std::vector<uint8_t>& bytes) {
  Status status = tools::write_file_atomically(r.out, bytes);
  if (status.ok() && r.emit_c) status = emit_source(bytes, r.out, r.emit_c_path, r.symbol);
  return status;
}

int export_main(int argc, char** argv) {
  const char* command = "rlshape-export";
  ExportRequest request;
  const int code = read_request(command, argc, argv, &request);
  if (code != kGoOn) return code;

  LoadedRun run;
  Status status = load_run(request.from, &run);
  if (!status.ok()) return fail(command, status.message(), 1);
  if (request.net == "p" && !run.has_potential) {
    return fail(command, "--net p: the run has no trained potential network (shaping off?)", 1);
  }
  const bool actor_critic = tools::is_actor_critic(run.algo);
  if (request.net == "q" && actor_critic) {
    return fail(command,
                std::string("--net q: the run is --algo ") + tools::algo_name(run.algo) +
                    "; its networks are pi and p",
                1);
  }
  if (request.net == "pi" && !actor_critic) {
    return fail(command, "--net pi: the run is --algo dqn; its networks are q and p", 1);
  }
  const std::vector<float>& parameters =
      request.net == "q" ? run.q : (request.net == "pi" ? run.pi : run.p);
  std::vector<uint8_t> bytes;
  std::string calibration_note;
  status = request.format == "rlsw"
               ? build_rlsw_bytes(request, run, parameters, &bytes, &calibration_note)
               : build_safetensors_bytes(request, run, parameters, &bytes);
  if (status.ok()) status = write_export(request, bytes);
  if (!status.ok()) return fail(command, status.message(), 1);

  const char* kind = request.format == "rlsw" ? (request.dtype == "int8" ? "rlsw int8" : "rlsw f32")
                                              : "safetensors f32";
  std::printf("wrote %s: %s of %s, %s, %s B%s\n", request.out.c_str(),
              request.net == "q" ? "Q" : (request.net == "pi" ? "pi" : "P"), request.from.c_str(),
              kind, grouped(bytes.size()).text, calibration_note.c_str());
  return 0;
}

}  // namespace
}  // namespace rls::tools::exporter

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "inspect") == 0) {
    return rls::tools::exporter::inspect_main(argc - 1, argv + 1, false);
  }
  if (argc >= 2 && std::strcmp(argv[1], "verify") == 0) {
    return rls::tools::exporter::inspect_main(argc - 1, argv + 1, true);
  }
  if (argc >= 2 && std::strcmp(argv[1], "emit-c") == 0) {
    return rls::tools::exporter::emit_c_main(argc - 1, argv + 1);
  }
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s\n", rls::tools::exporter::kUsage);
    return 2;
  }
  return rls::tools::exporter::export_main(argc, argv);
}
