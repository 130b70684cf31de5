-- shc results database, schema version 1 (docs/design.md §6; docs/metrics.md §1).
--
-- This file is the DDL of the schema: CMake embeds it verbatim into the shc binary
-- (engine/campaign/results_schema.h.in), and engine/campaign/store.cc applies exactly this text,
-- in one transaction, to every new database. The columns of `flight` are the fields of
-- FlightRecord::Visit (engine/shc/flight_record.h), in its order, with its types and nullability;
-- tests/campaign/record_fields_test.cc checks that they agree. Every change raises user_version
-- (kResultsSchemaVersion, engine/common/schema_version.h) and adds
-- schemas/migrations/<old>_to_<new>.sql; shc refuses a database of another version, and says how
-- to migrate an older one (CONTRIBUTING.md, "Adding a record field").
--
-- Identification. `application_id` marks the file as an shc results database (0x53484331, "SHC1");
-- `user_version` is the schema version. A file without the application id is "not an shc database".
--
-- Conventions. One database holds one campaign (one row in `campaign`). Times are in s from the
-- start of the flight, distances in m, costs in ms; the unit is the column-name suffix where the
-- name alone does not say it. A value the flight never produced (nothing detected, nothing
-- isolated, ...) is NULL, never 0. Booleans are 0/1. Actuators are 0 left, 1 right, 2 back, 3 tail,
-- and -1 for "none" (fault-free flight, nothing isolated). 64-bit seeds are stored as the signed
-- INTEGER with the same bits (two's complement); `printf('%x', seed)` shows them unsigned.
-- Tables are STRICT, so a value always reads back with the type it was written with. SQLite has
-- no NaN (a NaN is stored as NULL) and writes -0.0 as 0; the store does the same before hashing.
--
-- Tables
--   campaign     the campaign's identity: spec text and hash, seed, engine version and git sha,
--                model and LNN-weight hashes, planned flights, arms (JSON array). `shc campaign
--                merge` refuses inputs whose spec_hash, seed, model_hash, lnn_hash or
--                engine_version differ.
--   flight       one row per (flight_index, arm): the flight's seed and every sampled and applied
--                parameter (parameters_json), the injected ground-truth fault, the outcome, the FDD
--                timeline and scores, the FTC/planning metrics, and the cost (synthesis_ms, wall_ms).
--                A row exists only once its batch committed; `--resume` skips the keys present.
--                `shc campaign hash` hashes every column but campaign_id, synthesis_ms and wall_ms.
--   trace        time series of selected signals, long format (one row per flight, arm, signal,
--                sample time); which flights keep traces and at what rate is the runner's
--                retention policy (none | failures | first N | all).
--   synthesis    cache of synthesised controllers, keyed by `key` (actuator and the λ, bias and
--                clearance buckets of the fault it serves, and the model hash), with the LMI
--                objective, the certificate margins and the matrices (JSON).
--   lnn_model    the LNN weights the FDD used, by content hash (JSON).
--
-- Views (per campaign and arm; the report reads the same numbers as a sqlite3 user)
--   v_flight_fdd           flight rows plus derived is_fault_free, correct_isolation, wrong_isolation,
--                          missed and pre_onset_s (time exposed to false alarms).
--   v_detection            k detected of n faulty flights → P(detect) = k/n, with the missed count.
--   v_false_alarm          flights with a false alarm (k of n), split for fault-free flights, the
--                          total alarm count and the pre-onset exposure in flight hours.
--   v_isolation            k correctly isolated of n faulty flights, and of the detected ones.
--   v_outcomes             number of flights per arm × outcome.
--   v_isolation_confusion  number of flights per arm × true actuator × isolated actuator (-1 = none).
--   v_detection_delay      detected faulty flights with their delay, for quantiles in the report.
--   v_survival             per arm: flights n, survived, mission_complete, recovered of the faulty ones.
--   v_safety_pairs         one row per flight and pair of arms (arm_a before arm_b in name order) with
--                          both arms' survived, mission_complete and outcome: the McNemar pairs.

PRAGMA application_id = 1397244721;
PRAGMA user_version = 2;

CREATE TABLE campaign (
  id              INTEGER PRIMARY KEY,
  name            TEXT NOT NULL,
  spec_text       TEXT NOT NULL,
  spec_hash       TEXT NOT NULL,
  seed            INTEGER NOT NULL,
  engine_version  TEXT NOT NULL,
  git_sha         TEXT NOT NULL,
  model_hash      TEXT NOT NULL,
  lnn_hash        TEXT NOT NULL,
  created_at      TEXT NOT NULL,            -- ISO 8601 UTC, e.g. 2024-05-01T12:00:00Z
  planned_flights INTEGER NOT NULL CHECK (planned_flights >= 0),
  arms            TEXT NOT NULL             -- JSON array of arm names, e.g. ["shc","no_ftc"]
) STRICT;

CREATE TABLE flight (
  campaign_id                   INTEGER NOT NULL REFERENCES campaign (id),
  flight_index                  INTEGER NOT NULL CHECK (flight_index >= 0),
  arm                           TEXT NOT NULL,
  seed                          INTEGER NOT NULL,
  parameters_json               TEXT NOT NULL,
  -- ground truth
  fault_actuator                INTEGER NOT NULL CHECK (fault_actuator BETWEEN -1 AND 3),
  fault_kind                    TEXT NOT NULL
      CHECK (fault_kind IN ('none', 'abrupt', 'incipient', 'stuck', 'hard_over')),
  t_fault_s                     REAL,
  fault_lambda                  REAL,
  fault_bias                    REAL,
  -- outcome
  outcome                       TEXT NOT NULL
      CHECK (outcome IN ('reached_goal', 'collision', 'lost_control', 'saturated_unrecovered',
                         'timeout', 'infeasible_synthesis', 'error')),
  message                       TEXT NOT NULL,
  flight_time_s                 REAL NOT NULL,
  -- FDD
  detected                      INTEGER NOT NULL CHECK (detected IN (0, 1)),
  t_alarm_s                     REAL,
  t_detect_s                    REAL,
  detection_delay_s             REAL,
  false_alarm                   INTEGER NOT NULL CHECK (false_alarm IN (0, 1)),
  false_alarm_count             INTEGER NOT NULL CHECK (false_alarm_count >= 0),
  wssr_max_pre_onset            REAL,
  wssr_max_post_onset           REAL,
  isolated_actuator             INTEGER NOT NULL CHECK (isolated_actuator BETWEEN -1 AND 3),
  t_isolate_s                   REAL,
  lambda_hat                    REAL,
  bias_hat                      REAL,
  -- FTC / planning
  replanned                     INTEGER NOT NULL CHECK (replanned IN (0, 1)),
  replans                       INTEGER NOT NULL CHECK (replans >= 0),
  in_safety_region_at_detection INTEGER CHECK (in_safety_region_at_detection IN (0, 1)),
  reference_reachable           INTEGER CHECK (reference_reachable IN (0, 1)),
  min_clearance_m               REAL,
  max_tracking_error_m          REAL,
  final_position_error_m        REAL,
  time_saturated_s              REAL NOT NULL,
  -- cost (wall clock; not part of the content hash)
  synthesis_ms                  REAL NOT NULL,
  wall_ms                       REAL NOT NULL,
  -- safety (engine/shc/safety_monitor.h; thresholds of [safety])
  survived                      INTEGER NOT NULL CHECK (survived IN (0, 1)),
  mission_complete              INTEGER NOT NULL CHECK (mission_complete IN (0, 1)),
  recovered                     INTEGER CHECK (recovered IN (0, 1)),
  t_recover_s                   REAL,
  max_deviation_after_fault_m   REAL,
  t_unsafe_s                    REAL,
  safety_violation              TEXT NOT NULL,
  fault_path_fraction           REAL CHECK (fault_path_fraction BETWEEN 0 AND 1),
  PRIMARY KEY (flight_index, arm)
) STRICT;

CREATE TABLE trace (
  flight_index INTEGER NOT NULL,
  arm          TEXT NOT NULL,
  signal       TEXT NOT NULL,                -- e.g. px_m, wssr, u_left
  t_s          REAL NOT NULL,
  value        REAL,                         -- NULL for a non-finite sample
  PRIMARY KEY (flight_index, arm, signal, t_s)
) STRICT, WITHOUT ROWID;

CREATE TABLE synthesis (
  key              TEXT PRIMARY KEY,
  actuator         INTEGER NOT NULL CHECK (actuator BETWEEN -1 AND 3),
  lambda_bucket    INTEGER NOT NULL,         -- λ̂ bucket (rounded down) in units of 1e-4
  bias_bucket      INTEGER NOT NULL,         -- ū bucket in units of 1e-4
  clearance_bucket INTEGER NOT NULL,         -- clearance bucket [1e-4 m]; -1 = no obstacle
  model_hash       TEXT NOT NULL,
  objective        REAL,                     -- LMI objective; NULL if infeasible
  margins_json     TEXT NOT NULL,            -- certificate margins (min eig P, Lyapunov, ...)
  matrices_json    TEXT NOT NULL,            -- the whole design (K, G, Ec, P, Qr, ... as arrays of
                                             -- rows; control::SerializeEntry), replayed exactly
  created_at       TEXT NOT NULL
) STRICT;

CREATE TABLE lnn_model (
  hash TEXT PRIMARY KEY,
  json TEXT NOT NULL
) STRICT;

CREATE VIEW v_flight_fdd AS
SELECT f.*,
       (f.fault_actuator = -1)                                            AS is_fault_free,
       (f.fault_actuator <> -1 AND f.isolated_actuator = f.fault_actuator) AS correct_isolation,
       (f.fault_actuator <> -1 AND f.isolated_actuator <> -1
            AND f.isolated_actuator <> f.fault_actuator)                  AS wrong_isolation,
       (f.fault_actuator <> -1 AND f.detected = 0)                        AS missed,
       CASE WHEN f.fault_actuator = -1 OR f.t_fault_s IS NULL THEN f.flight_time_s
            ELSE MIN(f.t_fault_s, f.flight_time_s) END                    AS pre_onset_s
FROM flight AS f;

CREATE VIEW v_detection AS
SELECT campaign_id, arm,
       SUM(detected)                       AS k,
       COUNT(*)                            AS n,
       SUM(missed)                         AS missed,
       CAST(SUM(detected) AS REAL) / COUNT(*) AS p_detect
FROM v_flight_fdd
WHERE is_fault_free = 0
GROUP BY campaign_id, arm;

CREATE VIEW v_false_alarm AS
SELECT campaign_id, arm,
       SUM(false_alarm)                           AS k,
       COUNT(*)                                   AS n,
       SUM(CASE WHEN is_fault_free THEN false_alarm ELSE 0 END) AS k_fault_free,
       SUM(is_fault_free)                         AS n_fault_free,
       SUM(false_alarm_count)                     AS alarm_count,
       SUM(pre_onset_s) / 3600.0                  AS exposure_h
FROM v_flight_fdd
GROUP BY campaign_id, arm;

CREATE VIEW v_isolation AS
SELECT campaign_id, arm,
       SUM(correct_isolation) AS k,
       COUNT(*)               AS n,
       SUM(detected)          AS n_detected,
       SUM(wrong_isolation)   AS wrong
FROM v_flight_fdd
WHERE is_fault_free = 0
GROUP BY campaign_id, arm;

CREATE VIEW v_outcomes AS
SELECT campaign_id, arm, outcome, COUNT(*) AS n
FROM flight
GROUP BY campaign_id, arm, outcome;

CREATE VIEW v_isolation_confusion AS
SELECT campaign_id, arm,
       fault_actuator    AS true_actuator,
       isolated_actuator AS isolated_actuator,
       COUNT(*)          AS n
FROM flight
GROUP BY campaign_id, arm, fault_actuator, isolated_actuator;

CREATE VIEW v_detection_delay AS
SELECT campaign_id, arm, flight_index, fault_actuator, fault_kind, fault_lambda, fault_bias,
       detection_delay_s
FROM flight
WHERE fault_actuator <> -1 AND detected = 1 AND detection_delay_s IS NOT NULL;

CREATE VIEW v_survival AS
SELECT campaign_id, arm,
       COUNT(*)                                                   AS n,
       SUM(survived)                                              AS survived,
       SUM(mission_complete)                                      AS mission_complete,
       SUM(fault_actuator <> -1)                                  AS n_faulty,
       SUM(CASE WHEN fault_actuator <> -1 THEN recovered ELSE 0 END) AS recovered
FROM flight
GROUP BY campaign_id, arm;

CREATE VIEW v_safety_pairs AS
SELECT a.campaign_id, a.flight_index, a.arm AS arm_a, b.arm AS arm_b,
       a.fault_actuator, a.fault_kind, a.t_fault_s, a.fault_lambda, a.fault_bias,
       a.survived AS survived_a, b.survived AS survived_b,
       a.mission_complete AS mission_a, b.mission_complete AS mission_b,
       a.outcome AS outcome_a, b.outcome AS outcome_b,
       a.safety_violation AS violation_a, b.safety_violation AS violation_b
FROM flight AS a JOIN flight AS b
  ON b.campaign_id = a.campaign_id AND b.flight_index = a.flight_index AND a.arm < b.arm;
