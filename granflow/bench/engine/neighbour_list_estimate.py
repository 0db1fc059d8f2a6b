"""What neighbour lists would give sheared dumbbells: list sizes and lifetimes, measured.

    python -m granflow.bench.engine.neighbour_list_estimate [--n 2000] [--aspect 1]
    python -m granflow.bench.engine.neighbour_list_estimate --aspect 0 --periodic

Issue 16's first change replaces the 13-cell stencil scan of a prediction by a scan of
the body's neighbour list: the bodies whose centres are within r_list = range + skin
(range = 2 x bounding radius) when the list is built, valid until some pair of the list
could have closed the skin. Under Lees-Edwards the lists are kept in the frame of the
mean flow u(y) = shear_rate (y - ly / 2): a pair of the list at height difference
dy <= r_list drifts apart by shear_rate dy t, so body i's list (half the skin for each
body of a pair) expires at the first t with

    |d_i(t)| + shear_rate r_list t / 2 >= skin / 2,

d_i the body's displacement relative to the mean flow (the integral of v - u(y)). This
script measures, on a sheared steady state (area fraction 0.5, e 0.8, shear rate 1; with
``--periodic`` elastic bodies in a periodic box at T = 1, the C yardstick's scene):
the bodies in a list (mean over bodies, minimum image), the mean lifetime of a list,
and so the list rebuilds per collision (each rebuild is a wider cell scan plus a full
prediction, as the search horizon ends there), beside the candidates the engine scans
today: the bodies in the 13-cell stencil of cells of side >= range, counted the same
way (centres within the stencil's reach, 2 x range).

d_i is integrated from velocities sampled every ``--dt`` (collisions in between are
missed, so |d_i| is underestimated by at most a mean free path's worth of direction
changes: lifetimes are an upper bound at dt much above the mean free time; the default
0.005 is below it at these densities).
"""

import argparse
import math

import numpy as np

import granflow as gf


def minimum_image(state, i):
    """(rx, ry) from body i to every body through the Lees-Edwards minimum image."""
    lx, ly = state.box
    pos = state.positions
    dy = pos[:, 1] - pos[i, 1]
    ky = np.rint(dy / ly)
    ry = dy - ky * ly
    rx = pos[:, 0] - pos[i, 0] - ky * state.shear_offset
    rx -= lx * np.rint(rx / lx)
    return rx, ry


def neighbours_within(state, radius):
    """Mean number of other bodies with centres within ``radius``."""
    count = 0
    for i in range(state.n):
        rx, ry = minimum_image(state, i)
        count += int(np.count_nonzero(rx * rx + ry * ry < radius * radius)) - 1
    return count / state.n


def lifetimes(sim, boundary, r_list, skin, dt, t_end):
    """Mean list lifetime (time units) and collisions per body per time unit over the
    same stretch: each body's list is rebuilt at its expiry (module docstring), over
    ``t_end`` time units sampled every ``dt``. The lifetime is N t_end / rebuilds (the
    renewal rate, which lists still open at the end do not bias)."""
    state = sim.state
    n = state.n
    rate = boundary.shear_rate
    d = np.zeros((n, 2))
    age = np.zeros(n)
    rebuilds = 0
    collisions = 0
    t = 0.0
    while t < t_end:
        s = sim.state
        w = np.array(s.velocities)
        w[:, 0] -= boundary.streaming_velocity(np.mod(s.positions[:, 1], s.box[1]), s.box)
        log = sim.advance(dt)
        collisions += len(log)
        d += w * dt
        age += dt
        t += dt
        expired = np.hypot(d[:, 0], d[:, 1]) + 0.5 * rate * r_list * age >= 0.5 * skin
        rebuilds += int(np.count_nonzero(expired))
        d[expired] = 0.0
        age[expired] = 0.0
    return (n * t / rebuilds if rebuilds else math.inf), collisions / (n * t)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000)
    parser.add_argument("--aspect", type=float, default=1.0)
    parser.add_argument("--dt", type=float, default=0.005)
    parser.add_argument("--time", type=float, default=2.0, help="time units measured")
    parser.add_argument("--skins", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0])
    parser.add_argument("--periodic", action="store_true",
                        help="elastic bodies in a periodic box instead of sheared ones")
    args = parser.parse_args(argv)
    if args.n < 2 or not args.aspect >= 0.0 or not args.dt > 0.0 or not args.time > 0.0 \
            or not all(skin > 0.0 for skin in args.skins):
        parser.error("--n must be >= 2, --aspect >= 0, and --dt, --time and every skin > 0")
    shape = gf.Disk() if args.aspect == 0 else gf.FusedDisks.dumbbell(args.aspect)
    scene = (gf.Scene(shape, gf.NormalRestitution(1.0), gf.Periodic()) if args.periodic
             else gf.Scene(shape, gf.NormalRestitution(0.8), gf.LeesEdwards(1.0)))
    sim = gf.Simulation(scene, gf.initial_state(scene, args.n, 0.5, seed=1))
    sim.advance(10.0, record=False)           # to the steady state
    rng = 2.0 * scene.shape.bounding_radius
    start = sim.state
    stencil = neighbours_within(start, 2.0 * rng)
    what = "disks" if args.aspect == 0 else f"dumbbells L/D {args.aspect:g}"
    how = "periodic, elastic" if args.periodic else "sheared, e 0.8"
    print(f"{what}, {how}, N {args.n}, area fraction 0.5: range {rng:g}; "
          f"stencil reach 2 x range: {stencil:.1f} bodies")
    print("skin   list bodies   list life   collisions/body/time   rebuilds/collision")
    for skin in args.skins:
        sim_k = gf.Simulation(scene, start)
        r_list = rng + skin
        size = neighbours_within(start, r_list)
        life, nu = lifetimes(sim_k, scene.boundary, r_list, skin, args.dt, args.time)
        print(f"{skin:4g}   {size:11.1f}   {life:9.4f}   {nu:20.2f}   "
              f"{1.0 / (life * nu):18.3f}")


if __name__ == "__main__":
    main()
