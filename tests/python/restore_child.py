"""Child process of test_fmu_state.py: load the FMU anew, restore a serialized state, continue.

    python restore_child.py UNZIPDIR STATE_FILE K0 K1 OUT_FILE

Reads the serialized FMU state from STATE_FILE, sets it on a fresh instance, makes the
communication steps k*h for K0 <= k < K1 and writes strut.force and strut.stroke after each
step to OUT_FILE as raw little-endian float64.
"""

import struct
import sys

import fmpy

from oleostrut import fmu


def main(unzipdir, state_file, k0, k1, out_file):
    md = fmpy.read_model_description(unzipdir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = fmu.open_slave(unzipdir, md, name="restored")
    with open(state_file, "rb") as f:
        state = slave.deSerializeFMUstate(f.read())
    slave.setFMUstate(state)
    slave.freeFMUstate(state)
    rows = fmu.run_steps(slave, int(k0), int(k1), [vr["strut.force"], vr["strut.stroke"]])
    with open(out_file, "wb") as f:
        for row in rows:
            f.write(struct.pack("<2d", *row))
    slave.terminate()
    slave.freeInstance()


if __name__ == "__main__":
    main(*sys.argv[1:])
