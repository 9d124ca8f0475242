"""The paper's Fig. 4 sweep as Ray tasks: the follow-the-leader error E (eq. 14) of two
tubes of curvature κ = 12 1/m inserted together to 10 cm, against the angle Δ between them.

Each angle is one task: the robot is shipped to the workers once (pickled, ``ray.put``), each
task solves its deployment (200 steps × 1000 samples by default) and sends back an
``FtlResult``. ``ray.init()`` starts Ray on this machine; with ``--address auto`` (or
``ray://HOST:10001``) the same script runs on a cluster whose nodes have ``cannula``
installed.

    python crates/cannula-py/examples/fig4_ray.py                   # Ray, on this machine
    python crates/cannula-py/examples/fig4_ray.py --backend multiprocessing
    python crates/cannula-py/examples/fig4_ray.py --address auto    # an existing cluster

The same sweep runs through ``multiprocessing`` (``--backend multiprocessing``) or in this
process (``--backend serial``); all three give the same numbers, bit for bit.
"""

import argparse
import math
import multiprocessing
import sys
import time

import cannula

CURVATURE = 12.0  # 1/m, the κ = 12 curve of Fig. 4
TUBE_LENGTH = 0.30  # m
BENDING_STIFFNESS = 1.0  # N·m²
POISSON_RATIO = 0.3  # GJ = EI/(1 + ν)
INSERTION = 0.10  # m, both tubes together


def pair(curvature=CURVATURE):
    """The paper's pair of identical circular tubes (as examples/paper-pair.toml)."""
    tube = cannula.Tube(
        length=TUBE_LENGTH,
        curvature=curvature,
        bending_stiffness=BENDING_STIFFNESS,
        torsional_stiffness=BENDING_STIFFNESS / (1.0 + POISSON_RATIO),
    )
    return cannula.Robot([tube, tube])


def deployment(angle_deg, steps, samples):
    """All-together insertion from 0 to 10 cm with ψ(0) = [0, Δ] held."""
    rotation = [0.0, math.radians(angle_deg)]
    return cannula.Deployment(
        waypoints=[
            {"t": 0.0, "extension": [0.0, 0.0], "rotation": rotation},
            {"t": 1.0, "extension": [INSERTION, INSERTION], "rotation": rotation},
        ],
        steps=steps,
        samples=samples,
    )


def fig4_point(robot, angle_deg, steps, samples):
    """One point of the sweep (one task): the FtlResult at angle Δ (degrees)."""
    return robot.ftl(deployment(angle_deg, steps, samples))


def sweep_serial(angles, steps, samples, curvature=CURVATURE):
    robot = pair(curvature)
    return [fig4_point(robot, a, steps, samples) for a in angles]


def sweep_multiprocessing(angles, steps, samples, curvature=CURVATURE, processes=None):
    """The sweep on a process pool ("spawn": every argument and result is pickled)."""
    robot = pair(curvature)
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        return pool.starmap(fig4_point, [(robot, a, steps, samples) for a in angles])


def sweep_ray(angles, steps, samples, curvature=CURVATURE, address=None):
    """The sweep as Ray tasks; starts Ray (locally, or connects to `address`) if needed."""
    import ray

    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    if __name__ != "__main__":
        # This file may be imported from a folder the workers do not have on their path:
        # ship its functions by value.
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    task = ray.remote(fig4_point)
    robot = ray.put(pair(curvature))
    return ray.get([task.remote(robot, a, steps, samples) for a in angles])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--backend", choices=["ray", "multiprocessing", "serial"], default="ray")
    parser.add_argument("--address", help="Ray cluster address (default: start Ray here)")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--curvature", type=float, default=CURVATURE)
    parser.add_argument("--angles", type=float, nargs="+",
                        default=[5.0 * i for i in range(37)], help="Δ in degrees")
    args = parser.parse_args(argv)

    start = time.perf_counter()
    if args.backend == "ray":
        results = sweep_ray(args.angles, args.steps, args.samples, args.curvature, args.address)
    elif args.backend == "multiprocessing":
        results = sweep_multiprocessing(args.angles, args.steps, args.samples, args.curvature)
    else:
        results = sweep_serial(args.angles, args.steps, args.samples, args.curvature)
    seconds = time.perf_counter() - start

    lam = pair(args.curvature).bifurcation_parameter(INSERTION)
    print(f"Fig. 4, κ = {args.curvature:g} 1/m, λ = {lam:.4f}, {args.steps} steps × "
          f"{args.samples} samples, {len(results)} angles on {args.backend} in {seconds:.2f} s")
    print("angle_deg,ftl_error_mm,exact_possible")
    for a, r in zip(args.angles, results):
        print(f"{a:g},{r.ftl_error * 1e3:.6f},{r.exact_possible}")
    return results


if __name__ == "__main__":
    main()
