"""The live view as a person sees it: cik-view against the real service, opened in a real
headless Chromium (Debian's, driven over the DevTools protocol by Playwright), checked from
screenshots. Needs the ``view`` extra, ``playwright`` and ``/usr/bin/chromium`` (tests/run.sh
and .ci/run install them); it fails, never skips, when they are missing."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable
from urllib.parse import urlparse

import numpy as np
import pytest

import collisionik
from collisionik.view import OBSTACLE_COLOR, ROBOT_COLOR

from conftest import find_exe

CHROMIUM = os.environ.get("CIK_CHROMIUM", "/usr/bin/chromium")
#: Where to keep the last screenshot (the README's picture is made from it), if set.
SCREENSHOT = os.environ.get("CIK_VIEW_SCREENSHOT")
#: Generous bounds: swiftshader renders a frame in tens of milliseconds, the VM stalls.
SCENE_TIMEOUT_S = 60.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def near_color(image: np.ndarray, color: tuple[int, int, int]) -> np.ndarray:
    """Pixels of ``color``'s hue under any lighting: the same channel ratios, not too dark."""
    rgb = image[..., :3].astype(np.float64)
    c = np.asarray(color, dtype=np.float64)
    norm = np.linalg.norm(rgb, axis=-1)
    cos = (rgb @ c) / (norm * np.linalg.norm(c) + 1e-9)
    return (cos > 0.985) & (norm > 80)


def screenshot(page: Any) -> np.ndarray:
    import io

    from PIL import Image  # imageio's dependency, installed with viser

    png = page.screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def wait_until(what: str, check: Callable[[], bool], timeout_s: float = SCENE_TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if check():
            return
        time.sleep(0.25)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture
def viewer() -> Any:
    """A service, cik-view on it, and a headless Chromium page open on the view."""
    from playwright.sync_api import sync_playwright

    assert Path(CHROMIUM).is_file(), f"{CHROMIUM} missing (apt install chromium)"
    with collisionik.ServiceProcess("ur5", exe=find_exe()) as svc:
        port = free_port()
        view = subprocess.Popen(
            [sys.executable, "-m", "collisionik.view", "--instance", svc.instance, "--port", str(port)],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        try:
            assert view.stdout is not None
            seen = []
            for line in view.stdout:  # viser's banner first, then ours once it serves
                seen.append(line)
                if "cik-view: http://" in line:
                    break
            else:
                raise AssertionError("cik-view exited: " + "".join(seen))
            with sync_playwright() as pw:
                browser = pw.chromium.launch(
                    executable_path=CHROMIUM,
                    headless=True,
                    args=[
                        "--no-sandbox",
                        "--use-gl=angle",
                        "--use-angle=swiftshader",
                        "--enable-unsafe-swiftshader",
                    ],
                )
                page = browser.new_page(viewport={"width": 1200, "height": 800})
                requests: list[str] = []
                page.on("request", lambda r: requests.append(r.url))
                page.goto(f"http://127.0.0.1:{port}/")
                yield svc, page, requests
                browser.close()
        finally:
            view.terminate()
            view.wait(timeout=10)


def test_the_view_draws_the_robot_follows_a_dragged_goal_and_shows_new_obstacles(viewer: Any) -> None:
    svc, page, requests = viewer
    client = svc.connect()

    # The robot is drawn: its colour covers a fair area of the page.
    robot_pixels = lambda: int(near_color(screenshot(page), ROBOT_COLOR).sum())
    wait_until("the robot's capsules", lambda: robot_pixels() > 2000)
    before_image = screenshot(page)
    before_mask = near_color(before_image, ROBOT_COLOR)
    held = client.latest_solution()
    q_before = np.asarray(held.q if held is not None else client.robot_info().start)

    # Drag the goal's gizmo: press on its red (x) handle and pull it across the page.
    red = near_color(before_image, (255, 32, 96))
    ys, xs = np.nonzero(red)
    assert len(xs) > 20, "the goal gizmo is not drawn"
    start = (float(np.median(xs)), float(np.median(ys)))
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, 21):
        page.mouse.move(start[0] - 6 * k, start[1] + 4 * k)
        time.sleep(0.05)
    page.mouse.up()

    # The service's solution changed, and the drawn arm moved with it.
    def arm_moved() -> bool:
        s = client.latest_solution()
        return s is not None and float(np.max(np.abs(np.asarray(s.q) - q_before))) > 0.02

    wait_until("the service to answer the dragged goal", arm_moved)
    stats = client.stats()
    assert stats["goals_received"] >= 1
    wait_until(
        "the drawn arm to move",
        lambda: int((near_color(screenshot(page), ROBOT_COLOR) ^ before_mask).sum()) > 1500,
    )

    # An obstacle added by another client appears.
    amber = lambda: int(near_color(screenshot(page), OBSTACLE_COLOR).sum())
    before_box = amber()
    client.add_box(7, [0.08, 0.08, 0.08], [0.1, -0.45, 0.3])
    wait_until("the added box", lambda: amber() > before_box + 1000)
    # The panel's button adds a sphere in front of the tip, through the service.
    with_box = amber()
    page.get_by_role("button", name="Add sphere").click()
    wait_until("the viewer's sphere in the service", lambda: client.stats()["obstacles"] == 2)
    wait_until("the viewer's sphere drawn", lambda: amber() > with_box + 300)
    if SCREENSHOT:
        # The browser's "software WebGL" notice is about this VM, not the view.
        try:
            page.locator(".mantine-Notification-closeButton").first.click(timeout=2000)
            time.sleep(1.0)
        except Exception:  # noqa: BLE001 - the picture is made either way
            pass
        page.screenshot(path=SCREENSHOT)

    # Nothing was fetched from outside the host.
    outside = [u for u in requests if urlparse(u).scheme in ("http", "https", "ws", "wss") and urlparse(u).hostname != "127.0.0.1"]
    assert not outside, outside
    assert requests, "the page made no request at all"
