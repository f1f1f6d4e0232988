"""Sends a point cloud (a numpy (N, 3) array) as an obstacle, then reads how long its hull
took and the arm's clearance. ``python client-py/examples/point_cloud.py ur5``."""

import sys
import time

import numpy as np

import collisionik


def main(instance: str) -> None:
    rng = np.random.default_rng(0)
    cloud = rng.normal(size=(30_000, 3)) * [0.08, 0.05, 0.05]
    with collisionik.Client(instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        c.add_point_cloud(7, cloud, [0.6, 0.35, 0.35])
        while c.stats()["obstacles"] < 1:
            time.sleep(0.01)
        # Solve once more with the hull in the scene.
        sol = c.wait_for_goal(c.set_goal([0.0, 0.0, 0.0], relative=True), timeout=1.0)
        print(f"hull built in {c.stats()['last_shape_build_ns'] / 1e6:.2f} ms; clearance {sol.min_distance_m:.3f} m")
        c.remove_obstacle(7)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ur5")
