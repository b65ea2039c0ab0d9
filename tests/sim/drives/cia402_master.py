#!/usr/bin/python3
"""A small CiA 402 master written from CiA 301 / CiA 402 alone, with python-can: an
independent check of loom-sim's simulated drives on a SocketCAN interface.

It boots the nodes (NMT reset communication, boot-up messages), reads and checks the
device type 0x1000 and the identity 0x1018, checks that a download of the wrong length
is refused (0x06070012), configures the cycle period 0x1006, the interpolation period
0x60C2, RPDO1 (controlword + target position, with its deadline 0x1400:05) and TPDO1
(statusword + position actual) by the CiA 301 mapping procedure, the mode 0x6060 = 8
(CSP) and the heartbeat 0x1017, starts the nodes, enables the drives (0x06, 0x07, 0x0F
against the statusword) and has them follow CSP targets: a smooth move of every joint,
one RPDO per node and a SYNC per period. Nothing of loom is used.

Prints one line per step and a last line `result: ok` (exit 0) or `result: FAIL ...`
(exit 1). Usage: cia402_master.py --channel vcan0 --nodes 1-7 [--period-us 10000]
"""
import argparse
import math
import struct
import sys
import time

import can

NMT_START, NMT_PREOP, NMT_RESET_COMM = 0x01, 0x80, 0x82
COUNTS_PER_REV = 1 << 20  # the simulated drive's encoder (0x608F), per joint revolution
EXPECTED_VENDOR = 0x4C4F4F4D  # what its EDS says


class Fail(Exception):
    pass


class Master:
    def __init__(self, channel, nodes, period_s):
        self.bus = can.Bus(interface="socketcan", channel=channel, receive_own_messages=False)
        self.nodes = nodes
        self.period_s = period_s
        self.backlog = []  # frames read while waiting for something else
        self.emcys = []
        self.heartbeats = {}

    def send(self, cob_id, data):
        self.bus.send(can.Message(arbitration_id=cob_id, data=bytes(data), is_extended_id=False))

    def frames(self, timeout):
        """Every frame until `timeout` seconds have passed (the backlog first)."""
        while self.backlog:
            yield self.backlog.pop(0)
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            m = self.bus.recv(left)
            if m is None:
                return
            self.note(m)
            yield m

    def note(self, m):
        cob = m.arbitration_id
        if 0x081 <= cob <= 0x0FF and len(m.data) == 8:  # EMCY: error code, error register, 5 bytes
            code, register = struct.unpack_from("<HB", m.data)
            self.emcys.append((cob - 0x080, code, register))
            print(f"  EMCY node {cob - 0x080}: code 0x{code:04X} register 0x{register:02X}")
        if 0x701 <= cob <= 0x77F and len(m.data) == 1:
            self.heartbeats[cob - 0x700] = m.data[0]

    # --- NMT (CiA 301 7.2.8.3.1): 0x000, [command, node]
    def nmt(self, command, node=0):
        self.send(0x000, [command, node])

    def boot(self):
        self.nmt(NMT_RESET_COMM)
        booted = set()
        for m in self.frames(5.0):
            if 0x701 <= m.arbitration_id <= 0x77F and bytes(m.data) == b"\x00":
                booted.add(m.arbitration_id - 0x700)
                if booted >= set(self.nodes):
                    break
        if not booted >= set(self.nodes):
            raise Fail(f"no boot-up message from {sorted(set(self.nodes) - booted)}")
        print(f"boot-up from nodes {sorted(booted)}")

    # --- expedited SDO (CiA 301 7.2.4.3.3): request on 0x600+n, answer on 0x580+n
    def sdo(self, node, request):
        self.send(0x600 + node, request)
        index, sub = struct.unpack_from("<HB", bytes(request), 1)
        for m in self.frames(2.0):
            if m.arbitration_id == 0x580 + node and len(m.data) == 8:
                if struct.unpack_from("<HB", m.data, 1) == (index, sub):
                    return bytes(m.data)
            elif m.arbitration_id != 0x580 + node:
                pass
        raise Fail(f"node {node}: no SDO answer for 0x{index:04X}:{sub:02X}")

    def upload(self, node, index, sub):
        r = self.sdo(node, struct.pack("<BHB4x", 0x40, index, sub))
        cs = r[0]
        if cs == 0x80:
            raise Fail(f"node {node}: read of 0x{index:04X}:{sub:02X} aborted 0x{struct.unpack_from('<I', r, 4)[0]:08X}")
        if cs & 0xE3 != 0x43:
            raise Fail(f"node {node}: unexpected upload answer {r.hex()}")
        size = 4 - ((cs >> 2) & 3) if cs & 1 else 4
        return int.from_bytes(r[4:4 + size], "little"), size

    def download(self, node, index, sub, value, size):
        cs = 0x23 | ((4 - size) << 2)
        data = (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little") + bytes(4 - size)
        r = self.sdo(node, struct.pack("<BHB", cs, index, sub) + data)
        if r[0] == 0x60:
            return 0
        if r[0] == 0x80:
            return struct.unpack_from("<I", r, 4)[0]
        raise Fail(f"node {node}: unexpected download answer {r.hex()}")

    def write(self, node, index, sub, value, size):
        code = self.download(node, index, sub, value, size)
        if code:
            raise Fail(f"node {node}: write 0x{index:04X}:{sub:02X} = 0x{value:X} aborted 0x{code:08X}")

    def identify(self, node):
        device_type, size = self.upload(node, 0x1000, 0)
        if size != 4 or device_type & 0xFFFF != 402:
            raise Fail(f"node {node}: device type 0x{device_type:08X} is not a CiA 402 device")
        count, _ = self.upload(node, 0x1018, 0)
        ident = [self.upload(node, 0x1018, s)[0] for s in range(1, count + 1)]
        if count < 4 or ident[0] != EXPECTED_VENDOR:
            raise Fail(f"node {node}: identity {[hex(v) for v in ident]}, expected vendor 0x{EXPECTED_VENDOR:08X}")
        print(f"node {node}: device type 0x{device_type:08X}, vendor 0x{ident[0]:08X} product 0x{ident[1]:08X} "
              f"revision 0x{ident[2]:08X} serial {ident[3]}")
        # A wrong length is refused: 0x6060 is INTEGER8, written here with 2 bytes.
        code = self.download(node, 0x6060, 0, 8, 2)
        if code != 0x06070012:
            raise Fail(f"node {node}: 0x6060 written with 2 bytes answered 0x{code:08X}, expected 0x06070012")

    def configure(self, node):
        period_us = int(round(self.period_s * 1e6))
        self.write(node, 0x1006, 0, period_us, 4)             # communication cycle period, us
        self.write(node, 0x60C2, 1, period_us // 1000, 1)     # interpolation period value ...
        self.write(node, 0x60C2, 2, -3, 1)                    # ... times 10^-3 s
        # RPDO1: controlword (0x6040, 16 bit) + target position (0x607A, 32 bit), synchronous.
        self.write(node, 0x1400, 1, 0x80000200 + node, 4)     # invalid while mapping
        self.write(node, 0x1600, 0, 0, 1)
        self.write(node, 0x1600, 1, 0x60400010, 4)
        self.write(node, 0x1600, 2, 0x607A0020, 4)
        self.write(node, 0x1600, 0, 2, 1)
        self.write(node, 0x1400, 2, 1, 1)
        self.write(node, 0x1400, 5, 5 * period_us // 1000, 2)  # deadline: five periods, ms
        self.write(node, 0x1400, 1, 0x200 + node, 4)
        # TPDO1: statusword (0x6041) + position actual (0x6064), on every SYNC.
        self.write(node, 0x1800, 1, 0x80000180 + node, 4)
        self.write(node, 0x1A00, 0, 0, 1)
        self.write(node, 0x1A00, 1, 0x60410010, 4)
        self.write(node, 0x1A00, 2, 0x60640020, 4)
        self.write(node, 0x1A00, 0, 2, 1)
        self.write(node, 0x1800, 2, 1, 1)
        self.write(node, 0x1800, 1, 0x180 + node, 4)
        self.write(node, 0x1801, 1, 0x80000280 + node, 4)  # TPDO2 not used here
        self.write(node, 0x6060, 0, 8, 1)                  # cyclic synchronous position
        self.write(node, 0x1017, 0, 100, 2)                # heartbeat every 100 ms
        print(f"node {node}: configured (CSP, {period_us} us)")

    # --- the cycle: one RPDO per node, then SYNC (0x080, no data); TPDOs answer the SYNC
    def cycle(self, controlwords, targets, feedback):
        start = time.monotonic()
        for n in self.nodes:
            self.send(0x200 + n, struct.pack("<Hi", controlwords[n], targets[n]))
        self.send(0x080, [])
        got = set()
        for m in self.frames(max(0.5, 20 * self.period_s)):
            n = m.arbitration_id - 0x180
            if n in self.nodes and len(m.data) == 6:
                feedback[n] = struct.unpack("<Hi", m.data)
                got.add(n)
                if got >= set(self.nodes):
                    break
        if not got >= set(self.nodes):
            raise Fail(f"no TPDO1 from {sorted(set(self.nodes) - got)} after a SYNC")
        for n in self.nodes:
            sw = feedback[n][0]
            if sw & (1 << 10):
                raise Fail(f"node {n}: statusword 0x{sw:04X} has bit 10, reserved in CSP")
        time.sleep(max(0.0, self.period_s - (time.monotonic() - start)))


def state_of(sw):
    """CiA 402 Table 30."""
    if sw & 0x4F == 0x40:
        return "switch on disabled"
    if sw & 0x6F == 0x21:
        return "ready to switch on"
    if sw & 0x6F == 0x23:
        return "switched on"
    if sw & 0x6F == 0x27:
        return "operation enabled"
    if sw & 0x4F == 0x08:
        return "fault"
    return f"other (0x{sw:04X})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--channel", default="vcan0")
    ap.add_argument("--nodes", default="1-7", help="node IDs, e.g. 1-7 or 1,2,3")
    ap.add_argument("--period-us", type=int, default=10000)
    ap.add_argument("--move-rad", type=float, default=0.1, help="CSP move of every joint")
    ap.add_argument("--move-cycles", type=int, default=100)
    a = ap.parse_args()
    nodes = []
    for part in a.nodes.split(","):
        lo, _, hi = part.partition("-")
        nodes += list(range(int(lo), int(hi or lo) + 1))
    m = Master(a.channel, nodes, a.period_us * 1e-6)
    try:
        m.boot()
        for n in nodes:
            m.identify(n)
        for n in nodes:
            m.configure(n)
        m.nmt(NMT_START)
        feedback = {n: (0, 0) for n in nodes}
        cw = {n: 0x00 for n in nodes}
        targets = {n: 0 for n in nodes}
        m.cycle(cw, targets, feedback)
        targets = {n: feedback[n][1] for n in nodes}  # hold where each joint is
        for word, wanted in ((0x06, "ready to switch on"), (0x07, "switched on"), (0x0F, "operation enabled")):
            cw = {n: word for n in nodes}
            for _ in range(20):
                m.cycle(cw, targets, feedback)
                if all(state_of(feedback[n][0]) == wanted for n in nodes):
                    break
            states = {n: state_of(feedback[n][0]) for n in nodes}
            if any(s != wanted for s in states.values()):
                raise Fail(f"controlword 0x{word:02X}: states {states}, expected {wanted}")
            print(f"all nodes {wanted}")
        # CSP: a smooth (cubic) move of every joint, then a hold.
        start = dict(targets)
        step = a.move_rad * COUNTS_PER_REV / (2 * math.pi)
        worst = 0
        for k in range(a.move_cycles + 30):
            s = min(1.0, k / a.move_cycles)
            targets = {n: int(round(start[n] + step * (3 * s * s - 2 * s * s * s))) for n in nodes}
            m.cycle(cw, targets, feedback)
            if k > 0:
                worst = max(worst, max(abs(feedback[n][1] - previous[n]) for n in nodes))
            previous = dict(targets)
            if any(state_of(feedback[n][0]) != "operation enabled" for n in nodes):
                raise Fail(f"a drive left operation enabled: { {n: hex(feedback[n][0]) for n in nodes} }")
        final = max(abs(feedback[n][1] - targets[n]) for n in nodes) * 2 * math.pi / COUNTS_PER_REV
        lag = worst * 2 * math.pi / COUNTS_PER_REV
        print(f"CSP move of {a.move_rad} rad: largest lag behind the previous target {lag:.4f} rad, "
              f"final error {final:.5f} rad")
        if final > 0.01:
            raise Fail(f"final error {final:.4f} rad > 0.01 rad")
        if lag > 0.02:
            raise Fail(f"lag {lag:.4f} rad > 0.02 rad")
        if any(m.heartbeats.get(n) != 0x05 for n in nodes):
            raise Fail(f"heartbeats (state 0x05 operational expected): {m.heartbeats}")
        if any(code != 0 for _, code, _ in m.emcys):
            raise Fail(f"EMCY during the run: {m.emcys}")
        # Shut down, then back to pre-operational.
        cw = {n: 0x06 for n in nodes}
        for _ in range(3):
            m.cycle(cw, targets, feedback)
        m.nmt(NMT_PREOP)
        print("result: ok")
        return 0
    except Fail as e:
        print(f"result: FAIL {e}")
        return 1
    finally:
        m.bus.shutdown()


if __name__ == "__main__":
    sys.exit(main())
