"""Forward kinematics of `cik-bench fk` against pinocchio, an independent reference.

Every link frame of the chain (base included), expressed in the chain base's frame, must
match pinocchio's oMf[base]^-1 * oMf[link] to 1e-9 m and 1e-9 rad, over >= 100 seeded
random configurations within the joint limits plus the zero and the limit configurations.
"""

from __future__ import annotations

import zlib
from importlib import metadata
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

from conftest import ROBOTS_DIR
from fkref import PinocchioFk, compare, make_configs, urdf_chain

N_RANDOM = 128
EXPECTED_ROBOTS = {"ur5", "sawyer", "jaco7", "iiwa7", "hubo8"}
ROBOTS = sorted(p.parent.name for p in ROBOTS_DIR.glob("*/cik.toml"))


def seed_of(label: str) -> int:
    return zlib.crc32(label.encode())


def load_robot(name: str) -> dict:
    """cik.toml's URDF path, joint order, first chain and joint-limit overrides."""
    cfg = tomllib.loads((ROBOTS_DIR / name / "cik.toml").read_text())
    chain = cfg["chain"][0]
    overrides = {k: (float(v[0]), float(v[1])) for k, v in cfg.get("joint-limits-rad", {}).items()}
    urdf = ROBOTS_DIR / name / cfg["urdf"]
    links, joints = urdf_chain(urdf, chain["base"], chain["tip"])
    return {
        "urdf": urdf,
        "joints": list(cfg["joints"]),
        "base": chain["base"],
        "tip": chain["tip"],
        "overrides": overrides,
        "chain_links": links,
        "chain_joints": joints,
    }


def test_robot_folders_discovered():
    missing = EXPECTED_ROBOTS - set(ROBOTS)
    assert not missing, f"robot folders missing under {ROBOTS_DIR}: {sorted(missing)} (found {ROBOTS})"


@pytest.mark.parametrize("robot", ROBOTS)
def test_robot_mode_matches_pinocchio(robot, run_fk, write_configs):
    """`--robot NAME`: configurations in cik.toml's `joints` order."""
    r = load_robot(robot)
    by_name = {j.name: j for j in r["chain_joints"]}
    assert sorted(r["joints"]) == sorted(by_name), (
        f"{robot}: cik.toml joints {r['joints']} are not the movable joints of the URDF chain "
        f"{r['base']}..{r['tip']}: {list(by_name)}"
    )
    joints = [by_name[n] for n in r["joints"]]
    seed = seed_of(robot)
    configs = make_configs(joints, N_RANDOM, seed, r["overrides"])
    assert len(configs) >= 100
    out = run_fk("--robot", robot, "--q-file", str(write_configs(configs)), "--frames")
    stats = compare(
        f"{robot} --robot", configs, r["joints"], out, PinocchioFk(r["urdf"]), r["base"], r["chain_links"], seed
    )
    print(f"{robot} --robot: {stats}")


@pytest.mark.parametrize("robot", ROBOTS)
def test_urdf_mode_matches_pinocchio(robot, run_fk, write_configs):
    """`--urdf PATH --base B --tip T`: configurations in base-to-tip joint order."""
    r = load_robot(robot)
    joints = r["chain_joints"]
    order = [j.name for j in joints]
    seed = seed_of(robot + "/urdf")
    configs = make_configs(joints, N_RANDOM, seed, r["overrides"])
    out = run_fk(
        "--urdf", str(r["urdf"]), "--base", r["base"], "--tip", r["tip"],
        "--q-file", str(write_configs(configs)), "--frames",
    )
    stats = compare(
        f"{robot} --urdf", configs, order, out, PinocchioFk(r["urdf"]), r["base"], r["chain_links"], seed
    )
    print(f"{robot} --urdf: {stats}")


def example_robot_data_urdf(rel: str) -> Path:
    """A URDF shipped by the example-robot-data wheel (models only; no Python loaders needed)."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.fail("example-robot-data is not installed (pip install -r tests/python/requirements.txt)", pytrace=False)
    for f in dist.files or []:
        if str(f).replace("\\", "/").endswith("robots/" + rel):
            path = Path(dist.locate_file(f))
            if path.is_file():
                return path
    pytest.fail(f"example-robot-data {dist.version} ships no robots/{rel}", pytrace=False)


# Chains of example-robot-data's UR5. Its URDF root is `world` (world_joint -> base_link); the
# last two start above / inside the arm, so the base frame is not pinocchio's universe, and
# joints outside the chain move in pinocchio (randomised) but must not change the frames.
ERD_UR5_CHAINS = [
    ("base_link", "ee_link"),
    ("base_link", "tool0"),
    ("world", "tool0"),
    ("upper_arm_link", "ee_link"),
]


@pytest.mark.parametrize(("base", "tip"), ERD_UR5_CHAINS, ids=[f"{b}-{t}" for b, t in ERD_UR5_CHAINS])
def test_example_robot_data_ur5(base, tip, run_fk, write_configs):
    check_example_robot_data("ur5", "ur_description/urdf/ur5_robot.urdf", base, tip, run_fk, write_configs)


# The Panda's TCP frame hangs below two fixed joints off panda_link7, beside the fingers
# (prismatic, one a mimic): the chain ends there, the fingers move in pinocchio only.
@pytest.mark.parametrize("tip", ["panda_link7", "panda_hand_tcp"])
def test_example_robot_data_panda_tcp(tip, run_fk, write_configs):
    check_example_robot_data("panda", "panda_description/urdf/panda.urdf", "panda_link0", tip, run_fk, write_configs)


def check_example_robot_data(label: str, rel: str, base: str, tip: str, run_fk, write_configs) -> None:
    """Every chain frame of `cik-bench fk --urdf` against pinocchio at random configurations."""
    urdf = example_robot_data_urdf(rel)
    links, joints = urdf_chain(urdf, base, tip)
    order = [j.name for j in joints]
    seed = seed_of(f"erd-{label}/{base}/{tip}")
    configs = make_configs(joints, N_RANDOM, seed)
    out = run_fk("--urdf", str(urdf), "--base", base, "--tip", tip, "--q-file", str(write_configs(configs)), "--frames")
    stats = compare(f"example-robot-data {label} {base}..{tip}", configs, order, out, PinocchioFk(urdf), base, links, seed)
    print(f"erd {label} {base}..{tip}: {stats}")


SINGLE_CASES = [("robot", name) for name in ROBOTS] + [("urdf", "ur5")]


@pytest.mark.parametrize(("mode", "robot"), SINGLE_CASES, ids=[f"{m}-{r}" for m, r in SINGLE_CASES])
def test_single_q_equals_batch(mode, robot, run_fk, write_configs):
    """`--q a,b,...` prints one object whose tip pose (and frames) equal the --q-file result."""
    r = load_robot(robot)
    if mode == "robot":
        by_name = {j.name: j for j in r["chain_joints"]}
        joints = [by_name[n] for n in r["joints"]]
        select = ["--robot", robot]
    else:
        joints = r["chain_joints"]
        select = ["--urdf", str(r["urdf"]), "--base", r["base"], "--tip", r["tip"]]
    configs = make_configs(joints, 3, seed_of(f"single/{mode}/{robot}"), r["overrides"])[2:]  # upper limits + 3 random
    batch = run_fk(*select, "--q-file", str(write_configs(configs)), "--frames")
    assert isinstance(batch, list) and len(batch) == len(configs)
    for q, expected in zip(configs, batch):
        q_arg = ",".join(repr(v) for v in q)
        single = run_fk(*select, "--q", q_arg)
        assert isinstance(single, dict), f"--q printed {type(single).__name__}, expected one object"
        assert single["joint_names"] == expected["joint_names"]
        single_frames = run_fk(*select, "--q", q_arg, "--frames")
        for key in ("position", "quaternion"):
            got, want = single[key], expected[key]
            diff = max(abs(a - b) for a, b in zip(got, want))
            assert got == want, (
                f"{mode} {robot} q={q}: tip {key} of --q {got} != --q-file {want} (max diff {diff:.3e})"
                + (_ULP_HINT if diff < 1e-12 else "")
            )
        assert single_frames["frames"] == expected["frames"], f"q={q}: --q --frames differs from --q-file --frames"


_ULP_HINT = (
    "; an ulp-level difference means the two paths read different f64s from the same decimal "
    "text: --q parses with str::parse (exact), --q-file with serde_json, whose default float "
    "parser is not round-trip exact (enable serde_json's `float_roundtrip` feature)"
)
