#!/usr/bin/env python3
"""Summary of the oracle_fdd experiment (docs/oracle.md). Usage: analyse.py OUT_DIR [VARIANT...]

'survive' = outcome reached_goal or timeout (not lost_control, not saturated_unrecovered);
'safe' = reached_goal (the report's P(safe)). v_eq = (s - (1 - λ) ū) / λ is the command that holds
the faulty servo at its hover trim s; λ_eff = s / v_eq the effective ratio the AHC estimates."""
import json, math, os, sqlite3, sys

NAMES = ['left', 'right', 'back', 'tail']


def requests(path):
    out = {}
    for line in open(path):
        if line.startswith('EXP '):
            kv = dict(x.split('=') for x in line.split()[1:])
            out[(int(kv['flight']), kv['arm'])] = kv
    return out


def survive(o):
    return o in ('reached_goal', 'timeout')


def summary(out, name, trim):
    db = sqlite3.connect(os.path.join(out, name + '.sqlite'))
    rows = db.execute("select s.flight_index, s.outcome, o.outcome, o.fault_actuator, o.fault_lambda, o.fault_bias "
                      "from flight s join flight o on s.flight_index = o.flight_index "
                      "and s.arm = 'shc' and o.arm = 'oracle_fdd' order by s.flight_index").fetchall()
    req = requests(os.path.join(out, name + '.log'))
    n = lambda i, pred: sum(pred(r[i]) for r in rows)
    # Counted over the arms this run flew (a variant re-flies oracle_fdd only).
    infeasible = {a: (sum(1 for (f, arm), kv in req.items() if arm == a and kv['ok'] == '0')
                      if any(arm == a for (f, arm) in req) else 'not flown') for a in ('shc', 'oracle_fdd')}
    unholdable = sum(1 for r in rows if r[3] >= 0 and (trim[r[3]] - (1 - r[4]) * r[5]) / r[4] >= 1)
    print(f"{name}: shc safe {n(1, lambda o: o == 'reached_goal')} survive {n(1, survive)} | oracle_fdd safe "
          f"{n(2, lambda o: o == 'reached_goal')} survive {n(2, survive)} lost {n(2, lambda o: o == 'lost_control')} "
          f"saturated {n(2, lambda o: o == 'saturated_unrecovered')} timeout {n(2, lambda o: o == 'timeout')} | "
          f"infeasible post-fault designs shc {infeasible['shc']} oracle {infeasible['oracle_fdd']} "
          f"(faults with v_eq >= 1: {unholdable})")
    print(f"  survive only shc {[r[0] for r in rows if survive(r[1]) and not survive(r[2])]} "
          f"only oracle {[r[0] for r in rows if survive(r[2]) and not survive(r[1])]}; "
          f"safe only shc {[r[0] for r in rows if r[1] == 'reached_goal' != r[2]]} "
          f"only oracle {[r[0] for r in rows if r[2] == 'reached_goal' != r[1]]}")
    return rows, req


def table(rows, req, trim):
    print('flight actuator λ ū onset v_eq λ_eff | shc: t λ̂-cell v_cell ok outcome | oracle: cell v_cell ok outcome')
    for f, so, oo, a, lam, bias in rows:
        if survive(so) == survive(oo) and (so == 'reached_goal') == (oo == 'reached_goal'):
            continue
        s, o = req[(f, 'shc')], req[(f, 'oracle_fdd')]
        v = (trim[a] - (1 - lam) * bias) / lam
        cell = lambda x: math.floor(float(x) / 0.05 + 1e-9) * 0.05
        print(f"{f} {NAMES[a]} {lam:.3f} {bias:+.3f} {float(o['t']):.1f} {v:.3f} {trim[a] / v:.3f} | "
              f"{float(s['t']):.2f} {cell(s['lam_req']):.2f} {float(s['veq']):.3f} {s['ok']} {so} | "
              f"({cell(o['lam_req']):.2f}, {cell(o['bias_req']):+.2f}) {float(o['veq']):.3f} {o['ok']} {oo}")


def same_policy(out):
    """shc from shcup against oracle_fdd from up: the same fallback in both arms."""
    db = sqlite3.connect(os.path.join(out, 'shcup.sqlite'))
    db.execute("attach ? as u", (os.path.join(out, 'up.sqlite'),))
    rows = db.execute("select s.flight_index, s.outcome, o.outcome from flight s join u.flight o "
                      "on o.flight_index = s.flight_index and o.arm = 'oracle_fdd' where s.arm = 'shc' "
                      "order by s.flight_index").fetchall()
    print(f"shcup vs up: shc safe {sum(r[1] == 'reached_goal' for r in rows)} survive {sum(survive(r[1]) for r in rows)} | "
          f"oracle_fdd safe {sum(r[2] == 'reached_goal' for r in rows)} survive {sum(survive(r[2]) for r in rows)}")
    print(f"  survive only shc {[r[0] for r in rows if survive(r[1]) and not survive(r[2])]} "
          f"only oracle {[r[0] for r in rows if survive(r[2]) and not survive(r[1])]}; "
          f"safe only shc {[r[0] for r in rows if r[1] == 'reached_goal' != r[2]]} "
          f"only oracle {[r[0] for r in rows if r[2] == 'reached_goal' != r[1]]}")


def main():
    out = sys.argv[1]
    servos = json.load(open(os.path.join(out, 'trim.json')))['trim']['servos']
    trim = [servos[k] for k in NAMES]
    rows, req = summary(out, 'base', trim)
    table(rows, req, trim)
    for v in sys.argv[2:]:
        summary(out, v, trim)
    if 'up' in sys.argv[2:] and 'shcup' in sys.argv[2:]:
        same_policy(out)


if __name__ == '__main__':
    main()
