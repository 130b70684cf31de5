#pragma once
/// @file
/// Controller library: verified anti-windup designs (helicopter_synthesis.h) cached by bucket so
/// a campaign solves each distinct LMI once (docs/design.md §3 step 5).
///
/// Key. A design in deviation coordinates about an equilibrium is translation invariant (the
/// hover model does not depend on position, ψ_ref = 0), so the ISBP centre is NOT in the key;
/// the obstacle enters only through the clearance. A cached design is valid for a request when
/// the key holds everything the LMI data depend on:
///   model hash (parameters -> trim -> design model) · setup hash (weights, options, Ts, grid) ·
///   faulty actuator · λ̂ rounded DOWN to the grid · ū rounded DOWN to the grid ·
///   clearance rounded DOWN to the grid (or "none").
/// Rounding λ̂ and the clearance down is conservative (less effectiveness assumed, smaller
/// obstacle-free ball). The headroom is computed at the worst corner of the (λ̂, ū) grid cell
/// (SaturationHeadroom with the cell widths), so it holds for every request in the bucket.
///
/// Inactive obstacles. With Rs = I, Theorem 3 without its obstacle block is Theorem 2; if the
/// Theorem 2 design of the same fault already satisfies the obstacle bound (λ_max of its
/// position block of W <= c_bucket²), it is the optimum of Theorem 3 as well and is returned
/// without a solve (Entry::obstacle_active = false).
///
/// Thread-safety: Get() may be called from any thread. Lookups take a shared lock; a missing
/// key is synthesised under one library-wide mutex (CSDP is not reentrant anyway), re-checked
/// after acquiring it, so concurrent requests for one key solve once. The library owns no
/// global state: the caller owns the object (and the store, which must outlive it and be
/// thread-safe if Get() is called concurrently).

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>

#include "engine/control/helicopter_synthesis.h"

namespace shc::control {

/// What the caller asks for: the post-fault condition and the obstacle clearance.
struct DesignRequest {
  int actuator = -1;           ///< faulty actuator 0..3 (left right back tail); -1 = healthy.
  double effectiveness = 1.0;  ///< λ̂ of that actuator, in [0, 1].
  double bias = 0.0;           ///< ū̂, absolute normalised servo units, |ū| <= 1.
  /// Clearance [m] from the equilibrium to the nearest obstacle surface minus margins;
  /// +inf = no obstacle.
  double clearance_m = std::numeric_limits<double>::infinity();
};

/// Grid of the buckets.
struct LibraryOptions {
  double effectiveness_grid = 0.05;  ///< λ̂ bucket width.
  double bias_grid = 0.05;           ///< ū bucket width [normalised servo].
  double clearance_grid_m = 0.25;    ///< clearance bucket width [m].
  /// Clearances above this are treated as "no obstacle" [m] (far beyond any invariant set of
  /// the chapter's weights, whose position extent is ≈ 2 m).
  double max_clearance_m = 50.0;
  LqrWeights weights = ChapterWeights();
  AntiWindupOptions synthesis;       ///< saturation_levels are set per bucket.
  /// Optional clock [ms] for synthesis_ms (numerical modules read no clock themselves).
  std::function<double()> clock_ms;
};

/// One cached design.
struct LibraryEntry {
  std::string key;
  DesignRequest bucket;      ///< the rounded request the design was computed for.
  bool obstacle_active = false;  ///< Theorem 3 with a binding obstacle block was solved.
  VectorXd saturation_levels;    ///< u0 used (5).
  ExtendedSystem system;     ///< rebuilt from the basis (also for stored entries).
  AntiWindupResult result;   ///< outcome, matrices, objective, certificate.
  double synthesis_ms = 0.0; ///< wall time of the solve (0 without a clock or when loaded).
  bool loaded_from_store = false;
  bool ok() const { return result.outcome == AntiWindupOutcome::kSuccess; }
};

/// Serialisation of an entry's design (JSON text; doubles round-trip exactly). The extended
/// system is not serialised (rebuilt from the basis).
std::string SerializeEntry(const LibraryEntry& entry);
/// The certificate margins alone, as the "certificate" object of SerializeEntry.
std::string SerializeCertificate(const Certificate& certificate);
/// Parses SerializeEntry's text; std::nullopt if malformed.
std::optional<LibraryEntry> ParseEntry(const std::string& text);

/// Persistence hook (e.g. the campaign's SQLite `synthesis` table). Implementations must be
/// thread-safe if the library is used from several threads.
class ControllerStore {
 public:
  virtual ~ControllerStore() = default;
  /// The serialised entry stored under `key`, if any.
  virtual std::optional<std::string> Load(const std::string& key) = 0;
  /// Stores a freshly solved entry: `serialized` = SerializeEntry(entry); the entry gives the
  /// key, outcome, objective, certificate margins and matrices for table columns.
  virtual void Save(const LibraryEntry& entry, const std::string& serialized) = 0;
};

/// In-memory cache of designs for one design basis.
class ControllerLibrary {
 public:
  /// `store` may be null (memory only); it is not owned.
  ControllerLibrary(HelicopterDesignBasis basis, LibraryOptions options = {},
                    ControllerStore* store = nullptr);
  ControllerLibrary(const ControllerLibrary&) = delete;
  ControllerLibrary& operator=(const ControllerLibrary&) = delete;

  /// The design for the request's bucket: cached, loaded from the store, or synthesised.
  /// Never null; check entry->ok() (infeasible designs are cached as well).
  /// @throws std::logic_error for an out-of-range request (programmer error).
  std::shared_ptr<const LibraryEntry> Get(const DesignRequest& request);

  /// The rounded request and its key string.
  DesignRequest Bucket(const DesignRequest& request) const;
  std::string Key(const DesignRequest& bucket) const;

  int num_solves() const;   ///< LMI syntheses run by this library.
  int num_loads() const;    ///< entries taken from the store.
  std::size_t size() const; ///< cached keys (including obstacle-inactive aliases).
  const HelicopterDesignBasis& basis() const { return basis_; }
  const LibraryOptions& options() const { return options_; }
  const std::string& setup_hash() const { return setup_hash_; }

 private:
  std::shared_ptr<const LibraryEntry> Find(const std::string& key) const;
  std::shared_ptr<const LibraryEntry> Compute(const DesignRequest& bucket, const std::string& key);
  ExtendedSystem SystemFor(const DesignRequest& bucket) const;

  const HelicopterDesignBasis basis_;
  const LibraryOptions options_;
  ControllerStore* const store_;
  std::string setup_hash_;
  mutable std::shared_mutex map_mutex_;
  std::mutex synthesis_mutex_;
  std::map<std::string, std::shared_ptr<const LibraryEntry>> entries_;
  int num_solves_ = 0;  // guarded by map_mutex_
  int num_loads_ = 0;   // guarded by map_mutex_
};

}  // namespace shc::control
