"""CAN output (DESIGN 7): every CAN_TX frame of a SIL run decodes with cantools and the DBC,
its signals equal the NAV_SOLUTION values within the DBC scaling, the rolling counter
increments and the CRC verifies (crccheck's CRC-8/SAE-J1850, an independent
implementation). The python-can bridge forwards them to a virtual bus and logs ASC/BLF."""

import math

import can
import cantools
import pytest
from crccheck.crc import Crc8SaeJ1850
from oscnav_tools import can_bridge, paths

DEG = 180.0 / math.pi


def test_every_frame_decodes_and_matches_the_solution(baseline_run):
    log = baseline_run[1]
    db = cantools.database.load_file(str(paths.DBC))
    nav = {m.utime: m for m in log.messages["NAV_SOLUTION"]}
    frames = log.messages["CAN_TX"]
    assert len(frames) > 100
    last_counter = {}
    for f in frames:
        data = bytes(b & 0xFF for b in f.data[: f.dlc])
        sig = db.decode_message(f.id, data, decode_choices=False)
        crc = Crc8SaeJ1850.calc(bytes([f.id & 0xFF, (f.id >> 8) & 0xFF]) + data[:7])
        assert sig["CRC"] == crc, f"CRC mismatch on 0x{f.id:x}"
        if f.id in last_counter:
            assert sig["Counter"] == (last_counter[f.id] + 1) % 16
        last_counter[f.id] = sig["Counter"]
        n = nav[f.utime]
        if f.id == 0x100:
            assert sig["Latitude"] == pytest.approx(n.lat * DEG, abs=0.6e-7)
            assert sig["Altitude"] == pytest.approx(n.h, abs=0.051)
        elif f.id == 0x101:
            assert sig["Longitude"] == pytest.approx(n.lon * DEG, abs=0.6e-7)
            assert sig["SigmaVertical"] == pytest.approx(min(n.sigma_pos_ned[2], 25.5), abs=0.051)
        elif f.id == 0x102:
            for name, v in zip(("VelNorth", "VelEast", "VelDown"), n.v_ned, strict=True):
                assert sig[name] == pytest.approx(v, abs=0.0051)
        elif f.id == 0x103:
            assert sig["Roll"] == pytest.approx(n.attitude[0], abs=0.51e-4)
            assert sig["Pitch"] == pytest.approx(n.attitude[1], abs=0.51e-4)
            assert sig["Yaw"] == pytest.approx(n.attitude[2] % (2 * math.pi), abs=0.51e-4)
        elif f.id == 0x104:
            assert sig["ClockBias"] == pytest.approx(n.clock_bias, abs=0.0051)
            assert sig["ClockDrift"] == pytest.approx(n.clock_drift, abs=0.00051)
        elif f.id == 0x105:
            assert sig["Health"] == n.health and sig["Status"] == n.status
        elif f.id == 0x106:
            assert sig["Hpl"] == pytest.approx(min(n.hpl, 6553.5), abs=0.051)
            assert sig["Vpl"] == pytest.approx(min(n.vpl, 6553.5), abs=0.051)
            assert sig["HealthFlags"] == n.flags
    assert set(last_counter) == {0x100, 0x101, 0x102, 0x103, 0x104, 0x105, 0x106}


def test_bridge_forwards_to_a_virtual_bus_and_logs_asc_and_blf(baseline_run, tmp_path):
    log = baseline_run[1]
    frames = log.messages["CAN_TX"][:120]
    for suffix in ("asc", "blf"):
        rx = can.Bus(
            interface="virtual", channel=f"oscnav_test_{suffix}", receive_own_messages=False
        )
        tx = can.Bus(interface="virtual", channel=f"oscnav_test_{suffix}")
        bridge = can_bridge.Bridge(tx, str(tmp_path / f"out.{suffix}"))
        for f in frames:
            bridge.forward(f.encode())
        bridge.forward(b"garbage")
        bridge.close()
        got = [rx.recv(timeout=1.0) for _ in frames]
        tx.shutdown()
        rx.shutdown()
        assert bridge.forwarded == len(frames) and bridge.undecodable == 1
        assert [m.arbitration_id for m in got] == [f.id for f in frames]
        assert [bytes(m.data) for m in got] == [bytes(b & 0xFF for b in f.data) for f in frames]
        reader = can.ASCReader if suffix == "asc" else can.BLFReader
        logged = list(reader(str(tmp_path / f"out.{suffix}")))
        assert len(logged) == len(frames)
