-- Schema 1 -> 2: the safety fields of a flight (engine/shc/safety_monitor.h, docs/outcomes.md).
-- Rows of version 1 were never judged by the safety monitor: they get survived = 0,
-- mission_complete = 0 and safety_violation 'not judged (schema 1)'; re-fly the campaign to judge them.
ALTER TABLE flight ADD COLUMN survived INTEGER NOT NULL DEFAULT 0 CHECK (survived IN (0, 1));
ALTER TABLE flight ADD COLUMN mission_complete INTEGER NOT NULL DEFAULT 0 CHECK (mission_complete IN (0, 1));
ALTER TABLE flight ADD COLUMN recovered INTEGER CHECK (recovered IN (0, 1));
ALTER TABLE flight ADD COLUMN t_recover_s REAL;
ALTER TABLE flight ADD COLUMN max_deviation_after_fault_m REAL;
ALTER TABLE flight ADD COLUMN t_unsafe_s REAL;
ALTER TABLE flight ADD COLUMN safety_violation TEXT NOT NULL DEFAULT 'not judged (schema 1)';
ALTER TABLE flight ADD COLUMN fault_path_fraction REAL CHECK (fault_path_fraction BETWEEN 0 AND 1);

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

PRAGMA user_version = 2;
