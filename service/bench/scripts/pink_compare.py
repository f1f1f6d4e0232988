#!/usr/bin/env python3
"""Side by side: our solver (`cik-bench solve`) against pink's differential IK on the same goals.

pink (https://github.com/stephane-caron/pink) is pinocchio's differential inverse kinematics:
one quadratic program per instant, solved here with daqp, its velocity bounded by the joint
position and velocity limits. Both sides get the same robot (robots/<name>/robot.urdf, the
chain's joints and starting configuration and velocity limits from robots/<name>/cik.toml),
the same start and the same goal sequence: `cik-bench solve --goals-out FILE` writes the goals
it gives the solver (and the noise-free ones), and pink reads that file, so the noisy path's
noise is the same draw on both sides. Every instant is dt = 0.01 s; pink takes one step
(`solve_ik` then `integrate_inplace`) per instant.

Measures, the same on both sides: mean position error (m) and rotation error (rad) against the
goal given and against the noise-free goal, and the mean norms of the joint velocity,
acceleration and jerk by finite differences over the solutions (the starting configuration
first) with the instant dt.

Set-up (once) and run, from the repository root:

    python3 -m venv .venv-pink
    .venv-pink/bin/pip install pin-pink daqp pin numpy
    cargo build --release -p cik-bench
    .venv-pink/bin/python service/bench/scripts/pink_compare.py [--bench PATH/cik-bench]
        [--robots ur5,sawyer,jaco7,iiwa7,hubo8] [--periods 400,4000] [--json OUT.json]
    .venv-pink/bin/python service/bench/scripts/pink_compare.py --table OUT.json

It prints one table: robot, path, period, our configuration (`default`: the robot's weights;
`smooth0`: min-velocity, min-acceleration, min-jerk and null-velocity weights 0 and no tip
smoothing), our
and pink's mean errors and jerk, and the ratios ours / pink's; `--table` prints the table of a
saved `--json` run. With `--bench`, or cik-bench under $CARGO_TARGET_DIR (else target/). Runs
of 2000 solves, or one period at period 4000; our solves without a time cap. Where pink's QP
is infeasible (the jaco7's velocity limits) it holds still for that instant and says how
often. Not part of CI.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pink
from pink.limits import ConfigurationLimit, VelocityLimit
from pink.tasks import FrameTask

ROOT = Path(__file__).resolve().parents[3]
DT = 0.01
CONFIGS = {
    "default": [],
    "smooth0": [
        "--weight",
        "min-velocity=0",
        "--weight",
        "min-acceleration=0",
        "--weight",
        "min-jerk=0",
        "--weight",
        "null-velocity=0",
        "--tip-smoothing",
        "0",
    ],
}


def derivatives(qs: np.ndarray, dt: float) -> tuple[float, float, float]:
    """Mean norms of the joint velocity, acceleration and jerk by finite differences."""
    v = np.diff(qs, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    j = np.diff(a, axis=0) / dt
    return tuple(float(np.linalg.norm(x, axis=1).mean()) for x in (v, a, j))


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) between two unit quaternions (x, y, z, w), sign-invariant."""
    b = b if float(np.dot(a, b)) >= 0.0 else -b
    # |a - b| = 2 sin(angle / 4): accurate for small angles too.
    return 4.0 * float(np.arcsin(min(1.0, np.linalg.norm(a - b) / 2.0)))


class PinkRobot:
    """The chain of robots/<name> as a pinocchio model, with pink's IK step."""

    def __init__(self, name: str):
        folder = ROOT / "robots" / name
        cfg = tomllib.loads((folder / "cik.toml").read_text())
        self.joints = cfg["joints"]
        self.start = np.array(cfg["start"], dtype=float)
        self.tip = cfg["chain"][0]["tip"]
        urdf = (folder / cfg.get("urdf", "robot.urdf")).read_text()
        # Continuous joints become revolute ones within their <limit> (cik.toml's
        # joint-limits-rad below), so that q is one angle per joint as in cik-bench.
        urdf = re.sub(r'type="continuous"', 'type="revolute"', urdf)
        full = pin.buildModelFromXML(urdf)
        lock = [
            full.getJointId(n)
            for n in full.names[1:]
            if n not in self.joints and full.joints[full.getJointId(n)].nq > 0
        ]
        model = (
            pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        )
        ids = [model.getJointId(n) for n in self.joints]
        if model.nq != len(self.joints) or sorted(
            model.joints[i].idx_q for i in ids
        ) != list(range(model.nq)):
            raise SystemExit(f"{name}: pinocchio model does not match cik.toml's joints")
        self.order = [model.joints[i].idx_q for i in ids]  # cik order -> pinocchio q index
        vmax = cfg.get("velocity-limits-rad-s")
        for k, i in enumerate(self.order):
            if vmax is not None:
                model.velocityLimit[i] = vmax[k]
        for jname, (lo, hi) in cfg.get("joint-limits-rad", {}).items():
            i = model.joints[model.getJointId(jname)].idx_q
            model.lowerPositionLimit[i] = lo
            model.upperPositionLimit[i] = hi
        # A fixed joint named like the tip link has a frame of that name too, and pink looks
        # frames up by name alone: rename the other frames so the name means the link.
        for i, f in enumerate(model.frames):
            if f.name == self.tip and f.type != pin.BODY:
                f.name = f"{f.name}#{i}"
                model.frames[i] = f
        self.model = model
        self.data = model.createData()
        self.frame = model.getFrameId(self.tip, pin.BODY)

    def to_pin(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nq)
        out[self.order] = q
        return out

    def from_pin(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q)[self.order].copy()

    def tip_pose(self, q_pin: np.ndarray) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, q_pin)
        return self.data.oMf[self.frame].copy()

    def run(self, goals: np.ndarray) -> dict:
        """One pink step per goal line (k = 1, 2, ...); line 0 is the start tip pose."""
        q = self.to_pin(self.start)
        start = self.tip_pose(q)
        p0, q0 = goals[0, 1:4], goals[0, 4:8]
        if np.linalg.norm(start.translation - p0) > 1e-6 or quat_angle(
            pin.Quaternion(start.rotation).coeffs(), q0
        ) > 1e-6:
            raise SystemExit(
                "pinocchio's tip pose at the start differs from cik-bench's: "
                f"{start.translation} vs {p0}"
            )
        config = pink.Configuration(self.model, self.data, q)
        task = FrameTask(self.tip, position_cost=1.0, orientation_cost=1.0)
        limits = [ConfigurationLimit(self.model), VelocityLimit(self.model)]
        qs = [self.start.copy()]
        pe, re_, pe_clean, re_clean, times = [], [], [], [], []
        failures = 0
        for row in goals[1:]:
            p, quat = row[1:4], row[4:8]
            pc, qc = row[8:11], row[11:15]
            target = pin.SE3(pin.Quaternion(quat[3], *quat[:3]).matrix(), p)
            t0 = time.perf_counter()
            task.set_target(target)
            try:
                v = pink.solve_ik(config, [task], DT, solver="daqp", limits=limits)
            except pink.exceptions.NoSolutionFound:
                # Infeasible QP (q a hair outside a limit after integration): hold still
                # for this instant, counted.
                failures += 1
                v = np.zeros(self.model.nv)
            config.integrate_inplace(v, DT)
            times.append(time.perf_counter() - t0)
            tip = self.tip_pose(config.q)
            tq = pin.Quaternion(tip.rotation).coeffs()  # x, y, z, w
            pe.append(np.linalg.norm(tip.translation - p))
            re_.append(quat_angle(tq, quat))
            pe_clean.append(np.linalg.norm(tip.translation - pc))
            re_clean.append(quat_angle(tq, qc))
            qs.append(self.from_pin(config.q))
        vel, acc, jerk = derivatives(np.array(qs), DT)
        return {
            "pos_err_m": float(np.mean(pe)),
            "rot_err_rad": float(np.mean(re_)),
            "noise_free_pos_err_m": float(np.mean(pe_clean)),
            "noise_free_rot_err_rad": float(np.mean(re_clean)),
            "joint_vel_rad_s": vel,
            "joint_acc_rad_s2": acc,
            "joint_jerk_rad_s3": jerk,
            "step_us_median": float(np.median(times) * 1e6),
            "qp_failures": failures,
        }


def default_bench() -> str:
    target = os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target"))
    return str(Path(target) / "release" / "cik-bench")


def ours(bench, robot, path, period, instants, seed, config, goals_out=None) -> dict:
    cmd = [
        bench,
        "solve",
        "--robot",
        robot,
        "--scene",
        "free",
        "--path",
        path,
        "--period",
        str(period),
        "--instants",
        str(instants),
        "--seed",
        str(seed),
        "--dt",
        str(DT),
        # No wall-clock cap (pink has none): the motion is the same on a loaded machine.
        "--max-time-us",
        "0",
        "--json",
        *CONFIGS[config],
    ]
    if goals_out is not None:
        cmd += ["--goals-out", goals_out]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT)
    d = json.loads(out.stdout)
    return {
        "pos_err_m": d["pos_err_m"]["mean"],
        "rot_err_rad": d["rot_err_rad"]["mean"],
        "noise_free_pos_err_m": d["noise_free_pos_err_m"]["mean"],
        "noise_free_rot_err_rad": d["noise_free_rot_err_rad"]["mean"],
        "joint_vel_rad_s": d["joint_vel_rad_s"],
        "joint_acc_rad_s2": d["joint_acc_rad_s2"],
        "joint_jerk_rad_s3": d["joint_jerk_rad_s3"],
        "step_us_median": d["solve_us"]["median"],
    }


def print_table(rows: list) -> None:
    noisy = lambda r: r["path"] != "lissajous"  # noqa: E731
    print(
        "Errors: mean over instants, to the goal given (smooth path) or to the noise-free goal "
        "(noisy path); jerk: mean joint jerk norm (rad/s^3)."
    )
    head = (
        f"{'robot':7} {'path':16} {'period':>6} {'config':8} | {'pos mm':>8} {'pink':>8} "
        f"{'ratio':>6} | {'rot mrad':>8} {'pink':>8} | {'jerk':>9} {'pink':>9} {'ratio':>6} "
        f"| {'us':>5} {'pink':>5}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        key = "noise_free_" if noisy(r) else ""
        o, p = r["ours"], r["pink"]
        pe, pp = o[key + "pos_err_m"] * 1e3, p[key + "pos_err_m"] * 1e3
        re_, rp = o[key + "rot_err_rad"] * 1e3, p[key + "rot_err_rad"] * 1e3
        jo, jp = o["joint_jerk_rad_s3"], p["joint_jerk_rad_s3"]
        print(
            f"{r['robot']:7} {r['path']:16} {r['period']:6g} {r['config']:8} | {pe:8.4f} "
            f"{pp:8.4f} {pe / pp:6.2f} | {re_:8.4f} {rp:8.4f} | {jo:9.4g} {jp:9.4g} "
            f"{jo / jp:6.2f} | {o['step_us_median']:5.1f} {p['step_us_median']:5.0f}"
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", default=default_bench(), help="the cik-bench binary")
    ap.add_argument("--robots", default="ur5,sawyer,jaco7,iiwa7,hubo8")
    ap.add_argument("--paths", default="lissajous,lissajous-noisy")
    ap.add_argument("--periods", default="400,4000")
    ap.add_argument(
        "--instants", type=int, default=0, help="solves per run (default: max(2000, period))"
    )
    ap.add_argument("--seed", type=int, default=1, help="noise seed of lissajous-noisy")
    ap.add_argument("--json", help="also write every figure to this file")
    ap.add_argument("--table", help="only print the table of a file written by --json")
    args = ap.parse_args()
    if args.table:
        print_table(json.loads(Path(args.table).read_text()))
        return 0

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for robot in args.robots.split(","):
            pr = PinkRobot(robot)
            for path in args.paths.split(","):
                for period in [float(p) for p in args.periods.split(",")]:
                    instants = args.instants or max(2000, int(period))
                    goals_file = os.path.join(tmp, "goals.csv")
                    runs = {}
                    for i, config in enumerate(CONFIGS):
                        runs[config] = ours(
                            args.bench, robot, path, period, instants, args.seed, config,
                            goals_file if i == 0 else None,
                        )
                    goals = np.loadtxt(goals_file, delimiter=",")
                    theirs = pr.run(goals)
                    if theirs["qp_failures"]:
                        print(
                            f"{robot} {path} {period:g}: pink's QP was infeasible at "
                            f"{theirs['qp_failures']} instants (held still)",
                            file=sys.stderr,
                        )
                    for config, o in runs.items():
                        rows.append(
                            {
                                "robot": robot,
                                "path": path,
                                "period": period,
                                "config": config,
                                "instants": instants,
                                "ours": o,
                                "pink": theirs,
                            }
                        )
                    print(f"done {robot} {path} {period:g}", file=sys.stderr)

    print_table(rows)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
