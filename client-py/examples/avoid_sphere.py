"""A sphere moves through the arm's path while the end effector holds its pose; prints the
clearance. Start the service first (``cargo run --release -p cik-service -- --robot ur5``), then ``python client-py/examples/avoid_sphere.py ur5``."""

import sys
import time

import collisionik


def main(instance: str) -> None:
    with collisionik.Client(instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        forearm = [0.35, -0.02, 0.48]  # near the UR5's forearm at its start
        c.add_sphere(1, 0.06, [forearm[0], forearm[1] - 0.6, forearm[2]])
        pacer = collisionik.Pacer(20.0)  # one goal every 50 ms, on the CLOCK_MONOTONIC grid
        t0 = time.monotonic()
        while (t := time.monotonic() - t0) < 4.0:
            pacer.sleep()
            y = forearm[1] - 0.6 + min(0.4 * t, 1.2)
            c.move_obstacle(1, [forearm[0], y, forearm[2]])
            sol = c.wait_for_goal(c.set_goal([0.0, 0.0, 0.0], relative=True), timeout=1.0)
            print(f"t {t:4.2f} s  sphere y {y:+.3f} m  clearance {sol.min_distance_m:.3f} m  near={sol.near_collision}")
        c.remove_obstacle(1)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ur5")
