"""FMU state through FMPy's FMU2Slave: a serialized state restored in a fresh process continues
bit for bit; bad blobs are refused without crashing the process."""

from __future__ import annotations

import os
import struct
import subprocess
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from oleostrut import fmu

HERE = os.path.dirname(os.path.abspath(__file__))
# Save at k h, continue to K_END h (h = 1 ms): in the rebound (0.3 s, the wheel leaves the ground
# and the strut extends to the top-out stop) and in the first compression (0.1 s, through the peak).
WINDOWS = [(300, 600), (100, 400)]
K_SAVE, K_END = WINDOWS[0]


def to_bytes(rows) -> bytes:
    return b"".join(struct.pack("<2d", *row) for row in rows)


@pytest.fixture
def vr(variables):
    return {name: v.valueReference for name, v in variables.items()}


@pytest.fixture
def landing_at_save(unzipdir, model_description):
    """An instance run through the landing to t = 0.3 s."""
    slave = fmu.open_slave(unzipdir, model_description, name="original")
    fmu.run_steps(slave, 0, K_SAVE, [])
    yield slave
    slave.terminate()
    slave.freeInstance()


@pytest.mark.parametrize("k_save,k_end", WINDOWS, ids=[f"{a}ms-{b}ms" for a, b in WINDOWS])
def test_serialized_state_continues_bitwise_in_a_fresh_process(
    unzipdir, model_description, vr, tmp_path, k_save, k_end
):
    slave = fmu.open_slave(unzipdir, model_description, name="original")
    fmu.run_steps(slave, 0, k_save, [])
    outputs = [vr["strut.force"], vr["strut.stroke"]]
    state = slave.getFMUstate()
    blob = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    state_file, out_file = tmp_path / "state.bin", tmp_path / "child.bin"
    state_file.write_bytes(blob)

    expected = to_bytes(fmu.run_steps(slave, k_save, k_end, outputs))
    slave.terminate()
    slave.freeInstance()
    subprocess.run(
        [
            sys.executable,
            os.path.join(HERE, "restore_child.py"),
            unzipdir,
            str(state_file),
            str(k_save),
            str(k_end),
            str(out_file),
        ],
        check=True,
        cwd=HERE,
        timeout=300,
    )
    got = out_file.read_bytes()

    assert len(got) == len(expected) == 16 * (k_end - k_save)
    if got != expected:
        a = np.frombuffer(expected, "<f8").reshape(-1, 2)
        b = np.frombuffer(got, "<f8").reshape(-1, 2)
        i = int(np.argmax(np.any(a != b, axis=1)))
        pytest.fail(f"first difference at step {k_save + i}: original {a[i]}, restored {b[i]}")
    # The window is not trivial: the strut moves through it.
    strokes = np.frombuffer(expected, "<f8")[1::2]
    assert np.ptp(strokes) > 0.02


def test_state_round_trip_in_the_same_instance(landing_at_save, vr):
    slave = landing_at_save
    outputs = [vr["strut.force"], vr["strut.stroke"]]
    state = slave.deSerializeFMUstate(slave.serializeFMUstate(slave.getFMUstate()))
    first = to_bytes(fmu.run_steps(slave, K_SAVE, K_SAVE + 50, outputs))
    slave.setFMUstate(state)
    slave.freeFMUstate(state)
    again = to_bytes(fmu.run_steps(slave, K_SAVE, K_SAVE + 50, outputs))
    assert first == again


def corrupted(blob: bytes, guid: str) -> dict[str, bytes]:
    flipped = bytearray(blob)
    flipped[0] ^= 0xFF  # the magic
    bad = {
        "truncated to half": blob[: len(blob) // 2],
        "truncated by one byte": blob[:-1],
        "one byte too long": blob + b"\0",
        "bad magic": bytes(flipped),
        "empty": b"",
        "garbage": bytes(range(256)) * (1 + len(blob) // 256),
    }
    # Another model's or format version's blob: any byte of the header (magic, version, GUID)
    # changed, if the GUID is stored as text so that the header can be found from outside.
    at = blob.find(guid.encode())
    for i in range(at + len(guid) if at >= 0 else 0):
        other = bytearray(blob)
        other[i] ^= 0x01
        bad[f"header byte {i} changed"] = bytes(other)
    return bad


def test_bad_blobs_are_refused_and_the_instance_goes_on(landing_at_save, model_description, vr):
    slave = landing_at_save
    state = slave.getFMUstate()
    blob = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    before = slave.getReal([vr["strut.force"]])
    for what, bad in corrupted(blob, model_description.guid).items():
        with pytest.raises(FMICallException) as info:
            slave.deSerializeFMUstate(bad)
        assert info.value.status == fmi2Error, what
    # Nothing was changed by the refused blobs, and the instance still steps.
    assert slave.getReal([vr["strut.force"]]) == before
    fmu.run_steps(slave, K_SAVE, K_SAVE + 10, [])
