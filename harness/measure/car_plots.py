"""Figures of a four-wheel car's run (issue 13 item 8): what a vehicle engineer looks at first.

* ``top_view.png``  the path of the centre of gravity seen from above, the car's outline every 0.5 s
  (shaded darker as time goes on), the road's patches under it coloured by their road factor theta, and
  the cones of the ISO 3888-1 track where a steering driver follows it
* ``dynamics.png``  speed, yaw rate, side slip and steering wheel angle against time
* ``wheels.png``    the four wheels' braking slips and normal loads against time
* ``top_view.gif``  (``animate``) the top view as a film, 10 frames per simulated second
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import numpy as np

from .car_metrics import OVERHANG, SIDE, driver_of, steering_of
from ..system.roles import CORNERS, find

matplotlib.use("Agg")  # as plots.py: files, no screen
import matplotlib.pyplot as plt  # noqa: E402

#: how often the top view draws the car's outline [s]
OUTLINE_EVERY = 0.5
#: the least distance between two time labels of the top view [m]
LABEL_GAP = 4.0


def outline(X: float, Y: float, psi: float, lf: float, lr: float, half_width: float) -> np.ndarray:
    """The corners of the car's body rectangle in the ground frame (5 points, closed)."""
    body = np.array([[lf + OVERHANG, half_width], [-lr - OVERHANG, half_width], [-lr - OVERHANG, -half_width],
                     [lf + OVERHANG, -half_width], [lf + OVERHANG, half_width]])
    c, s = math.cos(psi), math.sin(psi)
    return np.column_stack([X + c * body[:, 0] - s * body[:, 1], Y + s * body[:, 0] + c * body[:, 1]])


def _road_patches(system, x_range, y_range) -> list:
    """(x0, x1, y0, y1, theta) rectangles of the first road's layout over the range, if its model object can
    say (``patches``); [] for a road that is not ours."""
    from abs_physics.registry import MODELS

    for comp in system.components.values():
        physics = MODELS.get(comp.model)
        if physics is None or physics.ROLE != "road":
            continue
        road = physics.from_values(comp.effective_parameters())
        return list(road.patches(x_range, y_range)) if hasattr(road, "patches") else []
    return []


def _scene(result, system):
    """(figure, axes, t, X, Y, psi, car parameters, half width): the top view's frame with the road drawn."""
    car = find(system, "car")
    p = car.effective_parameters()
    t = result.time
    X, Y, psi = (result[f"{car.name}.{n}"] for n in ("X", "Y", "psi"))
    half = 0.5 * max(p["track_f"], p["track_r"]) + SIDE
    pad = p["lf"] + OVERHANG + 2.0
    x_range = (float(np.min(X)) - pad, float(np.max(X)) + pad)
    y_range = (float(np.min(Y)) - pad, float(np.max(Y)) + pad)
    fig, ax = plt.subplots(figsize=(11, 4.8))
    _draw_road(ax, _road_patches(system, x_range, y_range))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m] (left)")
    ax.grid(True, alpha=0.3)
    return fig, ax, t, X, Y, psi, p, half


def _draw_road(ax, patches) -> None:
    """The road's patches, shaded by theta (nothing for a uniform road: it needs no legend)."""
    thetas = sorted({patch[4] for patch in patches})
    if len(thetas) < 2:
        return
    cmap = plt.cm.Blues
    for x0, x1, y0, y1, theta in patches:
        shade = 0.15 + 0.6 * thetas.index(theta) / (len(thetas) - 1)
        ax.fill([x0, x1, x1, x0], [y0, y0, y1, y1], color=cmap(shade), lw=0, zorder=0)
    for theta in thetas:
        ax.fill([], [], color=cmap(0.15 + 0.6 * thetas.index(theta) / (len(thetas) - 1)), label=f"road θ = {theta:g}")


#: the largest spacing of the cones drawn along a coned lane's edges [m] (each lane's ends always have one)
CONE_SPACING = 5.0


def cones(system, vehicle_width: float) -> np.ndarray:
    """(X, Y) of the cones of the ISO 3888-1 track a steering driver follows (its lanes' edges, widths from
    the vehicle width b: ``SteeringDriver.coned_lanes``), in the ground frame of the path's start pose;
    an empty (0, 2) array if no driver follows that track."""
    from abs_physics.registry import MODELS

    driver = driver_of(system)
    physics = MODELS.get(driver.model) if driver is not None else None
    if physics is None or not hasattr(physics, "coned_lanes"):
        return np.zeros((0, 2))
    model = physics.from_values(driver.effective_parameters())
    lanes, route = model.coned_lanes(vehicle_width), model.route
    if not lanes:
        return np.zeros((0, 2))
    points = []
    for x_from, x_to, centre, width in lanes:
        xs = np.linspace(x_from, x_to, int(math.ceil((x_to - x_from) / CONE_SPACING)) + 1)
        for edge in (centre - width / 2, centre + width / 2):
            points += [(x, edge) for x in xs]
    local = np.array(points)
    c, s = math.cos(route.psi0), math.sin(route.psi0)
    return np.column_stack([route.X0 + c * local[:, 0] - s * local[:, 1], route.Y0 + s * local[:, 0] + c * local[:, 1]])


def _draw_cones(ax, system, half_width: float) -> None:
    points = cones(system, 2.0 * half_width)
    if len(points):
        ax.plot(points[:, 0], points[:, 1], "^", color="darkorange", ms=4, ls="none",
                label=f"ISO 3888-1 cones (lanes for a car {2 * half_width:.2f} m wide)")


def top_view(result, system, path: Path) -> Path:
    fig, ax, t, X, Y, psi, p, half = _scene(result, system)
    _draw_cones(ax, system, half)
    ax.plot(X, Y, color="k", lw=1.2, label="path of the centre of gravity")
    times = np.arange(t[0], t[-1] + 1e-9, OUTLINE_EVERY)
    greys = plt.cm.Reds(np.linspace(0.35, 0.95, max(len(times), 1)))
    labelled = None  # where the last time label went: a car crawling to a stop would stack them
    for colour, when in zip(greys, times):
        i = min(int(np.searchsorted(t, when)), len(t) - 1)
        box = outline(X[i], Y[i], psi[i], p["lf"], p["lr"], half)
        ax.plot(box[:, 0], box[:, 1], color=colour, lw=1.0)
        if labelled is None or math.hypot(X[i] - labelled[0], Y[i] - labelled[1]) >= LABEL_GAP:
            ax.annotate(f"{t[i]:.1f} s", (X[i], Y[i] + half + 0.3), fontsize=7, ha="center", color=colour)
            labelled = (X[i], Y[i])
    ax.set_title(f"top view — {result.scenario} ({result.engine}); the car every {OUTLINE_EVERY:g} s", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def dynamics(result, system, path: Path) -> Path:
    car = find(system, "car")
    t = result.time
    steering = steering_of(system, car)
    panels = [("speed v [m/s]", result[f"{car.name}.v"]),
              ("yaw rate r [deg/s]", np.degrees(result[f"{car.name}.r"])),
              ("side slip β [deg] (unwrapped)", np.degrees(np.unwrap(result[f"{car.name}.beta"]))),
              ("steering wheel δ_sw [deg]", np.degrees(result[steering]) if steering and steering in result
               else np.zeros_like(t))]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 8.5), sharex=True)
    for ax, (label, y) in zip(axes, panels):
        ax.plot(t, y)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(f"vehicle dynamics — {result.scenario} ({result.engine})", fontsize=10)
    axes[-1].set_xlabel("time t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def wheels(result, system, path: Path) -> Path:
    car = find(system, "car")
    t = result.time
    R = float(car.effective_parameters()["R"])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for corner in CORNERS:
        vx, omega = result[f"{car.name}.vx_{corner}"], result[f"{car.name}.omega_{corner}"]
        top.plot(t, (vx - R * omega) / np.maximum(np.abs(vx), 0.1), label=corner)
        bottom.plot(t, result[f"{car.name}.Fz_{corner}"] / 1000.0, label=corner)
    top.set_ylabel("braking slip λ [1]", fontsize=8)
    bottom.set_ylabel("normal load F_z [kN]", fontsize=8)
    top.set_title(f"the four wheels — {result.scenario} ({result.engine})", fontsize=10)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=4)
    bottom.set_xlabel("time t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


#: frames of the animated top view per simulated second
FRAMES_PER_SECOND = 10


def animate(result, system, path: Path) -> Path:
    """The top view as a GIF: the path so far and the car where it is, FRAMES_PER_SECOND frames a second."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, ax, t, X, Y, psi, p, half = _scene(result, system)
    _draw_cones(ax, system, half)
    ax.plot(X, Y, color="0.8", lw=0.8)  # the whole path, faint: the frame does not jump
    trail, = ax.plot([], [], color="k", lw=1.2)
    body, = ax.plot([], [], color="tab:red", lw=1.5)
    clock = ax.set_title("", fontsize=10)
    frames = [min(int(np.searchsorted(t, when)), len(t) - 1)
              for when in np.arange(t[0], t[-1] + 1e-9, 1.0 / FRAMES_PER_SECOND)]

    def draw(i):
        trail.set_data(X[:i + 1], Y[:i + 1])
        box = outline(X[i], Y[i], psi[i], p["lf"], p["lr"], half)
        body.set_data(box[:, 0], box[:, 1])
        clock.set_text(f"{result.scenario} ({result.engine}) — t = {t[i]:.1f} s")
        return trail, body, clock

    FuncAnimation(fig, draw, frames=frames, blit=False).save(path, writer=PillowWriter(fps=FRAMES_PER_SECOND), dpi=80)
    plt.close(fig)
    return path


def car_figures(result, system, directory) -> list[Path]:
    """The three figures of the module docstring, written into ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    return [top_view(result, system, directory / "top_view.png"), dynamics(result, system, directory / "dynamics.png"),
            wheels(result, system, directory / "wheels.png")]
