#pragma once
/// @file
/// Shared pieces of the `shc` subcommands: the exit-code contract of docs/design.md §1 and helpers.
///   0 success · 1 internal failure · 2 bad input (names file, field, rule) · 3 a --require'd gate failed

#include <memory>
#include <cstdint>
#include <stdexcept>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/common/result.h"
#include "engine/model_io/model_file.h"
#include "engine/io/output_path.h"
#include "engine/io/writer_lock.h"

namespace shc::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitGateFailed = 3;

/// Thrown by a subcommand for invalid user input; main prints every diagnostic and exits 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics)
      : std::runtime_error(FormatDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}
  InputError(const std::string& key, const std::string& rule)
      : InputError(std::vector<Diagnostic>{Diagnostic{"", 0, 0, key, rule}}) {}
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// Thrown when a statistical gate fails; main exits 3.
class GateFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Default model file: campaigns/models/xcell60.toml under the working directory if present,
/// else under the source tree this binary was built from.
std::string DefaultModelPath();

/// The library that BLAS calls bind to in this process (CSDP's and SLICOT's: the first `dgemm_` in
/// the global scope), with OpenBLAS's configuration, threading and thread count if it is OpenBLAS,
/// e.g. ".../openblas-pthread/libopenblas.so.0 (OpenBLAS 0.3.21 ..., pthreads, 1 thread)".
std::string BlasLibraryDescription();

/// Runs OpenBLAS on the calling thread (openblas_set_num_threads(1)), if OpenBLAS is loaded: the
/// campaign's parallelism is TBB's, and one BLAS thread keeps every solve's summation order fixed.
/// Called once by main() before any command.
void UseOneBlasThread();

/// Loads a model file or throws InputError with all its diagnostics.
model_io::ModelFile LoadModelOrThrow(const std::string& path);

/// Writes a file atomically or throws InputError naming the path.
void WriteOutput(const std::string& path, const std::string& content);

/// A new directory of this process (mkdtemp in the system's temporary directory, named
/// `prefix`_XXXXXX) for a plot's data files and gnuplot script; InputError naming `output`
/// (the --plot target) if it cannot be made.
std::filesystem::path MakePlotDirectory(const std::string& prefix, const std::string& output);

/// Runs gnuplot on `script` (whose `set output` is dir/plot.svg) in `dir`, writes the SVG to
/// `output` atomically and removes `dir`, the directory MakePlotDirectory made; InputError with
/// gnuplot's log if gnuplot fails (and `dir` removed all the same).
void RenderPlot(const std::filesystem::path& dir, const std::string& script, const std::string& output);

/// Every file the command will write (io::CheckOutputTargets: not empty, a regular file if it
/// exists, not the same file as an input or another output), or InputError with every violation.
/// Called before any output is written.
void CheckOutputsOrThrow(const std::vector<io::OutputTarget>& outputs, const std::vector<std::string>& inputs);

/// The writer lock of the results database `db` (io::WriterLock), held by the caller for the
/// whole command; its notes (a stale lock taken over, an unfinished creation removed) go to
/// stderr. InputError naming the holder if another process holds it.
std::shared_ptr<io::WriterLock> LockDatabaseOrThrow(const std::string& db);
/// A command-line integer written in full: decimal digits with an optional leading '-', inside
/// [min, max]. No exponent, fraction, sign wrap-around or saturation ("-1", "1e23" and "2^64" are
/// not seeds). @throws InputError naming `key` and the rule.
std::int64_t ParseIntegerOrThrow(const std::string& text, const std::string& key, std::int64_t min,
                                 std::int64_t max);
/// As ParseIntegerOrThrow for [0, 2⁶⁴ − 1] (seeds); a '-' is rejected.
std::uint64_t ParseUnsignedOrThrow(const std::string& text, const std::string& key);

/// Eigen matrix → JSON array of rows.
template <class M>
nlohmann::json MatrixToJson(const M& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

/// Subcommand registration, one per file.
/// CLI11 callbacks return nothing: a finished command's non-zero exit code (every resource of the
/// command already released) leaves through std::exit, which flushes stdio.
void ExitIfNotOk(int code);

/// The `campaign` subcommand, whoever registers it first (check and run, hash and merge, keys).
CLI::App* GetOrAddCampaignCommand(CLI::App& app);

void RegisterModelCommands(CLI::App& app);
void RegisterReportCommands(CLI::App& app);  // report
void RegisterSynthCommands(CLI::App& app);  // synth
void RegisterFddCommands(CLI::App& app);    // lnn train, fdd calibrate
void RegisterCampaignStoreCommands(CLI::App& app);  // campaign hash | merge
void RegisterCampaignCheckCommand(CLI::App& app);   // campaign check
void RegisterCampaignRunCommand(CLI::App& app);     // campaign run (threads or MPI)
void RegisterFlyCommand(CLI::App& app);             // fly
void RegisterReplayCommand(CLI::App& app);          // replay
void RegisterSearchCommands(CLI::App& app);         // campaign search (after RegisterCampaignRunCommand)

}  // namespace shc::cli
