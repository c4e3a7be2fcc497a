"""A parameter sweep over input speeds on a process pool.

Each run is a pure function of its parameters, so runs can be farmed out as they are; each
worker reduces its result to a few numbers before returning (a 2 s run stores about 100 MB).

    python examples/speed_sweep.py [--speeds 30 40 50 60] [--t-end 1] [--jobs 2]
"""

import argparse
from concurrent.futures import ProcessPoolExecutor

from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.simulation import simulate, with_overrides


def run_one(speed_hz: float, t_end: float) -> dict:
    """Simulate one speed and return RMS values and the a_r1 amplitude at f_m (SI)."""
    result = simulate(with_overrides(load_run("default"), speed_hz=speed_hz, t_end=t_end))
    spectrum = result.spectrum("a_r1")
    f_m = result.metadata["mesh_frequency_hz"]
    t0 = spectrum.t_start
    return {"speed_hz": speed_hz, "f_m_hz": f_m, "a_r1_at_f_m": spectrum.amplitude_at(f_m),
            "a_r1_rms": result.rms("a_r1", t0), "delta_a_rms": result.rms("delta_a", t0),
            "misalignment_rms": result.rms("misalignment", t0)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[30.0, 40.0, 50.0, 60.0])
    parser.add_argument("--t-end", type=float, default=1.0, help="end time of each run [s]")
    parser.add_argument("--jobs", type=int, default=None, help="processes (default: all cores)")
    args = parser.parse_args(argv)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(run_one, args.speeds, [args.t_end] * len(args.speeds)))
    print(f"{'f_r1 [Hz]':>10} {'f_m [Hz]':>9} {'a_r1 at f_m [m/s^2]':>20} {'RMS delta_a [m]':>16} "
          f"{'RMS theta [rad]':>16}")
    for r in rows:
        print(f"{r['speed_hz']:10.4g} {r['f_m_hz']:9.5g} {r['a_r1_at_f_m']:20.4g} {r['delta_a_rms']:16.4g} "
              f"{r['misalignment_rms']:16.4g}")
    return rows


if __name__ == "__main__":
    main()
