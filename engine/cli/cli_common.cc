#include "engine/cli/cli_common.h"

#include <cstdio>
#include <cstdlib>
#include <charconv>
#include <filesystem>
#include <fstream>

#include <dlfcn.h>
#include <unistd.h>

#include "engine/io/atomic_file.h"

namespace shc::cli {

std::string DefaultModelPath() {
  const std::string relative = "campaigns/models/xcell60.toml";
  std::error_code ec;
  if (std::filesystem::exists(relative, ec)) return relative;
  return std::string(SHC_DATA_DIR) + "/" + relative;
}

std::string BlasLibraryDescription() {
  void* dgemm = ::dlsym(RTLD_DEFAULT, "dgemm_");
  Dl_info info{};
  if (dgemm == nullptr || ::dladdr(dgemm, &info) == 0 || info.dli_fname == nullptr) return "unknown";
  std::string out = info.dli_fname;
  using Config = char* (*)();
  using Parallel = int (*)();
  const auto config = reinterpret_cast<Config>(::dlsym(RTLD_DEFAULT, "openblas_get_config"));
  const auto parallel = reinterpret_cast<Parallel>(::dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
  Dl_info config_info{};
  const bool same_library = config != nullptr && ::dladdr(reinterpret_cast<void*>(config), &config_info) != 0 &&
                            config_info.dli_fbase == info.dli_fbase;
  using Threads = int (*)();
  const auto threads = reinterpret_cast<Threads>(::dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (same_library && parallel != nullptr && threads != nullptr) {
    const int mode = parallel();  // 0 sequential, 1 pthreads, 2 OpenMP
    const int n = threads();
    out += std::string(" (") + config() + ", " + (mode == 0 ? "sequential" : mode == 1 ? "pthreads" : "OpenMP") +
           ", " + std::to_string(n) + (n == 1 ? " thread)" : " threads)");
  }
  return out;
}

void UseOneBlasThread() {
  using SetThreads = void (*)(int);
  if (const auto set = reinterpret_cast<SetThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

model_io::ModelFile LoadModelOrThrow(const std::string& path) {
  Result<model_io::ModelFile> r = model_io::LoadModelFile(path);
  if (!r.ok()) throw InputError(r.errors());
  return std::move(r).value();
}

namespace {

template <class T>
bool ParseWhole(const std::string& text, T* value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value, 10);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::int64_t ParseIntegerOrThrow(const std::string& text, const std::string& key, std::int64_t min,
                                 std::int64_t max) {
  std::int64_t v = 0;
  if (!ParseWhole(text, &v) || v < min || v > max) {
    throw InputError(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                              "] written in decimal digits (got '" + text + "')");
  }
  return v;
}

std::uint64_t ParseUnsignedOrThrow(const std::string& text, const std::string& key) {
  std::uint64_t v = 0;
  if (text.empty() || text.front() == '-' || text.front() == '+' || !ParseWhole(text, &v)) {
    throw InputError(key, "must be an integer in [0, 18446744073709551615] written in decimal digits (got '" +
                              text + "')");
  }
  return v;
}

void WriteOutput(const std::string& path, const std::string& content) {
  const std::string error = io::WriteFileAtomically(path, content);
  if (!error.empty()) throw InputError(std::vector<Diagnostic>{{path, 0, 0, "", error}});
}

std::filesystem::path MakePlotDirectory(const std::string& prefix, const std::string& output) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw InputError(std::vector<Diagnostic>{{output, 0, 0, "--plot", "cannot create a temporary directory for gnuplot"}});
  }
  return pattern;
}

void RenderPlot(const std::filesystem::path& dir, const std::string& script, const std::string& output) {
  {
    std::ofstream file(dir / "plot.gp");
    file << script;
  }
  const std::string command = "gnuplot " + (dir / "plot.gp").string() + " > " + (dir / "gnuplot.log").string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::string svg, error;
  const bool rendered = status == 0 && io::ReadFile((dir / "plot.svg").string(), &svg, &error);
  std::string log;
  if (!rendered) io::ReadFile((dir / "gnuplot.log").string(), &log, &error);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);  // this process's own directory (MakePlotDirectory)
  if (!rendered) throw InputError(std::vector<Diagnostic>{{output, 0, 0, "--plot", "gnuplot failed: " + log}});
  WriteOutput(output, svg);
}

void CheckOutputsOrThrow(const std::vector<io::OutputTarget>& outputs, const std::vector<std::string>& inputs) {
  std::vector<Diagnostic> bad = io::CheckOutputTargets(outputs, inputs);
  if (!bad.empty()) throw InputError(bad);
}

std::shared_ptr<io::WriterLock> LockDatabaseOrThrow(const std::string& db) {
  Result<std::shared_ptr<io::WriterLock>> lock = io::WriterLock::Acquire(db);
  if (!lock.ok()) throw InputError(lock.errors());
  for (const std::string& note : lock.value()->notes()) std::fprintf(stderr, "note: %s: %s\n", db.c_str(), note.c_str());
  return std::move(lock).value();
}

void ExitIfNotOk(int code) {
  if (code == kExitOk) return;
  std::fflush(nullptr);
  std::exit(code);
}

CLI::App* GetOrAddCampaignCommand(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* sub) { return sub->get_name() == "campaign"; });
  if (!found.empty()) return found.front();
  CLI::App* campaign = app.add_subcommand("campaign", "Run, check, hash, merge and describe fault campaigns");
  campaign->require_subcommand(1);
  return campaign;
}

}  // namespace shc::cli
