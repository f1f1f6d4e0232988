"""Reference forward kinematics (pinocchio) and the comparison against `cik-bench fk` output.

Everything here is independent of the Rust code: the chain (links and movable joints from
base to tip) is read from the URDF with ElementTree, and every link frame is computed by
pinocchio and expressed in the chain base's frame as oMf[base]^-1 * oMf[link].
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

# Tolerances from the task: every link frame, position in metres, rotation angle in radians.
POS_TOL_M = 1e-9
ROT_TOL_RAD = 1e-9
# Our quaternions must be unit (a non-unit quaternion would not be a rotation).
QUAT_NORM_TOL = 1e-9

MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    kind: str  # URDF type
    parent: str
    child: str
    lower: float | None  # None when the URDF gives no (usable) bound
    upper: float | None


def read_urdf_joints(urdf: Path) -> dict[str, UrdfJoint]:
    """Top-level <joint> elements, keyed by child link (transmission <joint>s are not direct children)."""
    root = ET.parse(urdf).getroot()
    by_child: dict[str, UrdfJoint] = {}
    for j in root.findall("joint"):
        kind = j.get("type")
        parent = j.find("parent").get("link")
        child = j.find("child").get("link")
        lower = upper = None
        lim = j.find("limit")
        if lim is not None and kind in ("revolute", "prismatic"):
            lower = float(lim.get("lower", "0"))
            upper = float(lim.get("upper", "0"))
        by_child[child] = UrdfJoint(j.get("name"), kind, parent, child, lower, upper)
    return by_child


def urdf_chain(urdf: Path, base: str, tip: str) -> tuple[list[str], list[UrdfJoint]]:
    """Links base..tip (base included) and the movable joints between them, base to tip."""
    by_child = read_urdf_joints(urdf)
    links = [tip]
    joints: list[UrdfJoint] = []
    cursor = tip
    while cursor != base:
        if cursor not in by_child:
            raise AssertionError(f"{urdf}: no path from {base!r} to {tip!r} (stuck at {cursor!r})")
        j = by_child[cursor]
        joints.append(j)
        cursor = j.parent
        links.append(cursor)
        if len(links) > len(by_child) + 1:
            raise AssertionError(f"{urdf}: cycle above {tip!r}")
    links.reverse()
    joints.reverse()
    return links, [j for j in joints if j.kind in MOVABLE]


def sampling_range(joint: UrdfJoint, override: tuple[float, float] | None = None) -> tuple[float, float]:
    """Range to draw random values from: the limits, or [-pi, pi] for continuous/huge-range joints."""
    lo, hi = override if override is not None else (joint.lower, joint.upper)
    if joint.kind == "continuous" or lo is None or hi is None:
        return -math.pi, math.pi
    if joint.kind == "revolute" and (hi - lo) > 2 * math.pi:
        return -math.pi, math.pi
    return lo, hi


def limit_values(joint: UrdfJoint, override: tuple[float, float] | None = None) -> tuple[float, float]:
    """The joint's own bounds (for the edge configurations): the limits, or +-pi when unbounded."""
    lo, hi = override if override is not None else (joint.lower, joint.upper)
    if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)):
        return -math.pi, math.pi
    return lo, hi


def make_configs(
    joints: list[UrdfJoint],
    n_random: int,
    seed: int,
    overrides: dict[str, tuple[float, float]] | None = None,
) -> list[list[float]]:
    """n_random seeded random configurations plus zero, all-lower and all-upper ones."""
    overrides = overrides or {}
    rng = np.random.default_rng(seed)
    ranges = [sampling_range(j, overrides.get(j.name)) for j in joints]
    bounds = [limit_values(j, overrides.get(j.name)) for j in joints]
    configs = [[0.0] * len(joints), [b[0] for b in bounds], [b[1] for b in bounds]]
    lo = np.array([r[0] for r in ranges])
    hi = np.array([r[1] for r in ranges])
    for row in rng.uniform(lo, hi, size=(n_random, len(joints))):
        configs.append([float(v) for v in row])
    return configs


class PinocchioFk:
    """Pinocchio model of a URDF, giving link frames relative to any link."""

    def __init__(self, urdf: Path):
        self.urdf = urdf
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()

    def frame_id(self, link: str) -> int:
        if not self.model.existFrame(link, pin.BODY):
            raise AssertionError(f"pinocchio has no BODY frame {link!r} in {self.urdf}")
        return self.model.getFrameId(link, pin.BODY)

    def q_vector(self, values: dict[str, float], rng: np.random.Generator) -> np.ndarray:
        """pinocchio q from joint values by name. Joints not named get random values, so
        frames that do not depend on them are checked not to depend on them."""
        m = self.model
        q = pin.neutral(m)
        for jid in range(1, m.njoints):
            name = m.names[jid]
            jm = m.joints[jid]
            if name in values:
                v = values[name]
            elif jm.nq in (1, 2):
                v = float(rng.uniform(-math.pi, math.pi))
            else:
                continue
            if jm.nq == 1:
                q[jm.idx_q] = v
            elif jm.nq == 2:  # continuous joint: (cos, sin)
                q[jm.idx_q] = math.cos(v)
                q[jm.idx_q + 1] = math.sin(v)
            else:
                raise AssertionError(f"joint {name!r} has nq={jm.nq} in pinocchio; expected 1 or 2")
        for name in values:
            if not m.existJointName(name):
                raise AssertionError(f"pinocchio has no joint {name!r} in {self.urdf}")
        return q

    def frames(self, q: np.ndarray, base: str, links: list[str]) -> list[pin.SE3]:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        base_inv = self.data.oMf[self.frame_id(base)].inverse()
        return [base_inv * self.data.oMf[self.frame_id(link)] for link in links]


def _quat_mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) arrays in (x, y, z, w) order."""
    pv, pw = p[..., :3], p[..., 3:]
    qv, qw = q[..., :3], q[..., 3:]
    v = pw * qv + qw * pv + np.cross(pv, qv)
    w = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    return np.concatenate([v, w], axis=-1)


def rotation_angle(q_ours: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Angle (rad) of the relative rotation, sign-invariant, accurate for tiny angles
    (atan2 of the vector part instead of acos of the dot product)."""
    conj = q_ref * np.array([-1.0, -1.0, -1.0, 1.0])
    rel = _quat_mul(conj, q_ours / np.linalg.norm(q_ours, axis=-1, keepdims=True))
    return 2.0 * np.arctan2(np.linalg.norm(rel[..., :3], axis=-1), np.abs(rel[..., 3]))


def compare(
    label: str,
    configs: list[list[float]],
    joint_order: list[str],
    results: list[dict],
    ref: PinocchioFk,
    base: str,
    links: list[str],
    seed: int,
) -> dict:
    """Checks every frame of every result against pinocchio; raises AssertionError with the
    worst cases (configuration, link, first diverging link on the chain, magnitudes)."""
    assert isinstance(results, list), f"{label}: expected a JSON array, got {type(results).__name__}"
    assert len(results) == len(configs), f"{label}: {len(results)} results for {len(configs)} configurations"
    rng = np.random.default_rng(seed ^ 0x5EED)
    n, k = len(configs), len(links)
    p_ours = np.empty((n, k, 3))
    q_ours = np.empty((n, k, 4))
    p_ref = np.empty((n, k, 3))
    q_ref = np.empty((n, k, 4))
    for i, (q, out) in enumerate(zip(configs, results)):
        assert out["joint_names"] == joint_order, (
            f"{label}: joint_names {out['joint_names']} != expected {joint_order}"
        )
        got_links = [f["link"] for f in out["frames"]]
        assert got_links == links, f"{label}: frames are {got_links}, expected chain {links}"
        # The top-level pose is the tip's.
        assert out["position"] == out["frames"][-1]["position"], f"{label}: top-level position is not the tip frame's"
        assert out["quaternion"] == out["frames"][-1]["quaternion"], f"{label}: top-level quaternion is not the tip frame's"
        ref_frames = ref.frames(ref.q_vector(dict(zip(joint_order, q)), rng), base, links)
        for j, (f, r) in enumerate(zip(out["frames"], ref_frames)):
            p_ours[i, j] = f["position"]
            q_ours[i, j] = f["quaternion"]
            p_ref[i, j] = r.translation
            q_ref[i, j] = pin.Quaternion(r.rotation).coeffs()  # (x, y, z, w)

    norm_err = np.abs(np.linalg.norm(q_ours, axis=-1) - 1.0)
    pos_err = np.linalg.norm(p_ours - p_ref, axis=-1)
    rot_err = rotation_angle(q_ours, q_ref)
    stats = {
        "configs": n,
        "frames": k,
        "max_pos_err_m": float(pos_err.max()),
        "max_rot_err_rad": float(rot_err.max()),
        "max_quat_norm_err": float(norm_err.max()),
    }
    bad = (pos_err > POS_TOL_M) | (rot_err > ROT_TOL_RAD) | (norm_err > QUAT_NORM_TOL)
    if bad.any():
        lines = [f"{label}: {int(bad.sum())} of {n * k} frames differ from pinocchio; {stats}"]
        bad_cfg = np.nonzero(bad.any(axis=1))[0]
        # Per link: how many configurations fail first there (the joint into that link is suspect).
        first = {}
        for i in bad_cfg:
            j0 = int(np.argmax(bad[i]))
            first[links[j0]] = first.get(links[j0], 0) + 1
        lines.append(f"first diverging link on the chain (config count): {first}")
        worst = np.argsort(-(pos_err.max(axis=1) + rot_err.max(axis=1)))[:3]
        for i in worst:
            if not bad[i].any():
                continue
            j0 = int(np.argmax(bad[i]))
            lines.append(
                f"  config #{i} q={configs[i]}: first bad link {links[j0]!r} "
                f"(parent {links[j0 - 1] if j0 else None!r}) pos_err={pos_err[i, j0]:.3e} m "
                f"rot_err={rot_err[i, j0]:.3e} rad; ours p={p_ours[i, j0].tolist()} q={q_ours[i, j0].tolist()} "
                f"pinocchio p={p_ref[i, j0].tolist()} q={q_ref[i, j0].tolist()}"
            )
        raise AssertionError("\n".join(lines))
    return stats
