#!/usr/bin/env python3
"""Check every FMU in a directory with two independent FMI hosts.

For each NAME.fmu: fmpy.validate_fmu reports no problem (schema and model-structure rules);
the modelDescription.xml inside equals modelDescription/NAME.xml (a stale FMU is an error);
fmpy.simulate_fmu runs it for 2 s with a 1 ms communication step; libcosimpy loads it and
steps it for 2 s at 1 ms. (fmpy's validation never loads the binary, so all three matter.)

Usage: check_fmus.py [FMU_DIR]   (default: $CARGO_TARGET_DIR/fmus or target/fmus)
Exits non-zero with a message naming the FMU and the failed check.
"""
import math
import os
import sys
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STOP = 2.0
STEP = 1e-3


def fail(msg):
    print(f"check_fmus: FAILED: {msg}", file=sys.stderr)
    sys.exit(1)


def check_one(path):
    import fmpy
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)  # libcosim turns FMU debug logging on; keep errors only

    name = os.path.splitext(os.path.basename(path))[0]
    from fmpy.validation import validate_fmu

    problems = validate_fmu(path)
    if problems:
        fail(f"{name}: fmpy.validate_fmu: " + "; ".join(str(p) for p in problems))

    with zipfile.ZipFile(path) as z:
        inside = z.read("modelDescription.xml").decode("utf-8")
        mid = fmpy.read_model_description(path).coSimulation.modelIdentifier
        if f"binaries/linux64/{mid}.so" not in z.namelist():
            fail(f"{name}: binaries/linux64/{mid}.so missing from the FMU")
    checked_in = os.path.join(ROOT, "modelDescription", name + ".xml")
    if os.path.isfile(checked_in):
        with open(checked_in, encoding="utf-8") as f:
            if f.read() != inside:
                fail(f"{name}: the FMU's modelDescription.xml differs from {checked_in}; rerun scripts/build-fmus")

    md = fmpy.read_model_description(path)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    try:
        res = fmpy.simulate_fmu(
            path,
            fmi_type="CoSimulation",
            start_time=0.0,
            stop_time=STOP,
            step_size=STEP,
            output_interval=STEP,
            output=outputs,
        )
    except Exception as e:  # fmpy raises on any fmi2Error
        fail(f"{name}: fmpy.simulate_fmu: {e}")
    if len(res) < int(STOP / STEP):
        fail(f"{name}: fmpy.simulate_fmu returned {len(res)} rows, expected about {int(STOP / STEP) + 1}")
    if abs(res["time"][-1] - STOP) > 1e-9:
        fail(f"{name}: fmpy.simulate_fmu stopped at t = {res['time'][-1]}, expected {STOP}")
    for o in outputs:
        col = res[o]
        if not all(math.isfinite(float(x)) for x in col):
            fail(f"{name}: output {o} is not finite in the fmpy run")

    execution = CosimExecution.from_step_size(step_size=int(STEP * 1e9))
    slave = CosimLocalSlave(fmu_path=os.path.abspath(path), instance_name=name)
    index = execution.add_local_slave(local_slave=slave)
    if index < 0:
        fail(f"{name}: libcosimpy could not load the FMU")
    if not execution.simulate_until(target_time=int(STOP * 1e9)):
        fail(f"{name}: libcosimpy simulate_until({STOP} s) failed")
    status = execution.status()
    t = status.current_time / 1e9
    if abs(t - STOP) > 1e-9:
        fail(f"{name}: libcosimpy reached t = {t}, expected {STOP}")
    return len(outputs)


def main():
    if len(sys.argv) > 1:
        fmu_dir = sys.argv[1]
    else:
        target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
        fmu_dir = os.path.join(target, "fmus")
    try:
        import fmpy  # noqa: F401
        import libcosimpy  # noqa: F401
    except ImportError as e:
        fail(f"{e}; run .ci/run (it creates .venv with fmpy and libcosimpy)")
    if not os.path.isdir(fmu_dir):
        fail(f"{fmu_dir} does not exist; run scripts/build-fmus first")
    fmus = sorted(f for f in os.listdir(fmu_dir) if f.endswith(".fmu"))
    if not fmus:
        fail(f"no .fmu in {fmu_dir}; run scripts/build-fmus first")
    for f in fmus:
        n = check_one(os.path.join(fmu_dir, f))
        print(f"check_fmus: {f}: validate_fmu ok, fmpy {STOP} s ok ({n} outputs finite), libcosimpy {STOP} s ok")
    print(f"check_fmus: {len(fmus)} passed, 0 failed")


if __name__ == "__main__":
    main()
