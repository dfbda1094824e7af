"""make derive: regenerate the committed rigs' C (generated/<rig>/) and build the standard vehicle
models (generated/maglev_bogie, generated/maglev_car_4: derive, write C, compile), with timings."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from maglev_sym.codegen.library import GeneratedLibrary
from maglev_sym.codegen.model import GENERATED, generate
from maglev_sym.models import REGISTRY
from maglev_sym.vehicle.catalog import STANDARD, vehicle_model


def build_vehicle_model(name: str, out: Path, log=print) -> dict:
    """Derive, generate and compile one standard vehicle model; returns the times [s] and C size."""
    t0 = time.perf_counter()
    recipe = vehicle_model(*STANDARD[name]).recipe
    directory = generate(recipe, out / name, log=log)
    t1 = time.perf_counter()
    lib = GeneratedLibrary(directory)
    lib.shared_library()
    t2 = time.perf_counter()
    info = {"generate_s": t1 - t0, "compile_s": t2 - t1, "c_bytes": lib.manifest["c_bytes"]}
    log(f"{name}: compiled in {info['compile_s']:.1f} s ({info['generate_s'] + info['compile_s']:.1f} s in all)")
    return info


def main(argv=None) -> int:
    known = sorted(REGISTRY) + sorted(STANDARD)
    ap = argparse.ArgumentParser(prog="python -m derive", description=__doc__)
    ap.add_argument("models", nargs="*", help=f"models to derive (default: all of {known})")
    ap.add_argument("--out", type=Path, default=GENERATED, help="output directory (default: generated/)")
    args = ap.parse_args(argv)
    unknown = [m for m in args.models if m not in known]
    if unknown:
        print(f"unknown model(s) {unknown}; known: {known}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    for name in args.models or known:
        if name in REGISTRY:
            generate(REGISTRY[name]().recipe, args.out / name)
        else:
            build_vehicle_model(name, args.out)
    print(f"derive: {time.perf_counter() - t0:.1f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
