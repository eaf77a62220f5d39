#!/usr/bin/env python3
"""Checks a downlink's space packets (tm.bin) against its JSON-lines telemetry (telemetry.jsonl) of the
same run, decoding the packets with an implementation independent of the rover's: the Python
`spacepackets` package. The format checked is the one core/src/agent/pus.rs documents: one packet per
line, in the same order; TM, APID 100, unsegmented, sequence counts 0, 1, 2 ...; PUS-C, time reference
status 0, destination 0, a counter per message type; the time field CUC 4+2 of the line's tick; the
CRC-16; service 1 for the telecommand files' verdicts and their telecommands' execution (request ID of
the file, failure code = the line's `code` or its cause's) and service 5 for the rest (severity by event, event ID = the line's `id`); each packet's data
ending with its line.

    check.py DOWNLINK_DIR [--tick SECONDS]

Prints what it checked; exits 1 on the first packet that does not match (saying which and why).
"""

import argparse
import collections
import json
import sys
from pathlib import Path

from spacepackets.ccsds.spacepacket import PacketId, PacketType, SequenceFlags, parse_space_packets
from spacepackets.ecss.defs import PusVersion
from spacepackets.ecss.pus_1_verification import ManagedParamsVerification, Service1Tm
from spacepackets.ecss.tm import PusTm

APID = 100
TIME_LEN = 6  # CUC 4+2, no P-field
MAX_LINE = 315  # longer lines are sent cut: {"tick":..,"id":..,"truncated":true}

# The service 5 subtype (severity) of every event that is not a file's verdict.
SEVERITY = {
    **dict.fromkeys(
        ["GoalPosted", "GoalFeedback", "GoalDeferred", "Observed", "Dispatched", "PlanReady", "PlanToken", "Replanning",
         "AutonomyChanged", "Restored", "ColdStart"], 1),
    **dict.fromkeys(["LatencyExceeded", "Lost", "DeadlineMissed", "GoalImpossible"], 2),
    **dict.fromkeys(["NoPlan", "ProblemError", "CommandFailed", "CapacityExceeded", "CheckpointFailed"], 3),
    **dict.fromkeys(["ReactorFailed", "PlanInvalid"], 4),
}
# The service 1 subtype of the telecommand files' verdicts and their telecommands' execution reports.
VERIFICATION = {"TcAccepted": 1, "TcRejected": 2, "TcStarted": 3, "TcCompleted": 7, "TcFailed": 8}
# The failure code of a telecommand's execution failure (TM[1,8]), by cause.
CAUSE_CODE = {"Refused": 0, "Failed": 1, "Dropped": 2, "Aborted": 3}


class Mismatch(Exception):
    pass


def expect(what, got, want):
    if got != want:
        raise Mismatch(f"{what}: {got!r}, expected {want!r}")


def cuc(seconds_micros):
    """The CUC 4+2 field of a time in microseconds: whole seconds, then 2^-16 s rounded down."""
    seconds, micros = divmod(seconds_micros, 1_000_000)
    return seconds.to_bytes(4, "big") + ((micros << 16) // 1_000_000).to_bytes(2, "big")


def check_packet(n, raw, line, fields, tick_us, counters):
    tm = PusTm.unpack(raw, timestamp_len=TIME_LEN)  # verifies the CRC-16
    sp = tm.space_packet_header
    expect("CCSDS version", sp.ccsds_version, 0)
    expect("packet type", sp.packet_type, PacketType.TM)
    expect("secondary header flag", sp.sec_header_flag, True)
    expect("APID", sp.apid, APID)
    expect("sequence flags", sp.seq_flags, SequenceFlags.UNSEGMENTED)
    expect("sequence count", sp.seq_count, n % 16384)
    expect("packet length", sp.packet_len, len(raw))
    sec = tm.pus_tm_sec_header
    expect("PUS version", sec.pus_version, PusVersion.PUS_C)
    expect("time reference status", sec.spacecraft_time_ref, 0)
    expect("destination ID", sec.dest_id, 0)
    expect("time (CUC 4+2 of the line's tick)", tm.timestamp, cuc(fields["tick"] * tick_us))
    event = fields["event"]
    service = 1 if event in VERIFICATION else 5
    subtype = VERIFICATION.get(event) or SEVERITY.get(event)
    if subtype is None:
        raise Mismatch(f"event {event} is in no table of core/src/agent/pus.rs (nor of this checker)")
    expect("service, subtype", (tm.service, tm.message_subtype), (service, subtype))
    expect("message type counter", sec.message_counter, counters[(service, subtype)] % 65536)
    counters[(service, subtype)] += 1
    text = line.encode()
    if len(text) > MAX_LINE:
        text = json.dumps({"tick": fields["tick"], "id": fields["id"], "truncated": True}, separators=(",", ":")).encode()
    if service == 5:
        expect("event ID", int.from_bytes(tm.source_data[:2], "big"), fields["id"])
        expect("auxiliary data (the JSON line)", tm.source_data[2:], text)
        return
    report = Service1Tm.from_tm(tm, ManagedParamsVerification(bytes_step_id=1, bytes_err_code=2))
    request = report.tc_req_id
    expect("request ID packet type", request.tc_packet_id.ptype, PacketType.TC)
    expect("request ID secondary header flag", request.tc_packet_id.sec_header_flag, True)
    expect("request ID APID", request.tc_packet_id.apid, APID)
    expect("request ID sequence flags", request.tc_psc.seq_flags, SequenceFlags.UNSEGMENTED)
    expect("request ID sequence count (the file's)", request.tc_psc.seq_count, (fields["sequence"] or 0) % 16384)
    if subtype % 2 == 1:
        expect("data after the request ID (the JSON line)", tm.source_data[4:], text)
    else:
        code = fields["code"] if event == "TcRejected" else CAUSE_CODE[fields["cause"]]
        expect("failure code", report.error_code.val, code)
        expect("failure data (the JSON line)", report.failure_notice.data, text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("downlink", type=Path, help="the folder with tm.bin and telemetry.jsonl")
    parser.add_argument("--tick", type=float, default=1.0, help="the tick length in seconds (gotcha run: 1)")
    args = parser.parse_args()
    tick_us = round(args.tick * 1_000_000)
    tm = (args.downlink / "tm.bin").read_bytes()
    lines = (args.downlink / "telemetry.jsonl").read_text().splitlines()
    parsed = parse_space_packets(tm, [PacketId(PacketType.TM, True, APID)])
    try:
        expect("bytes of tm.bin in no packet", (parsed.skipped_ranges, parsed.scanned_bytes), ([], len(tm)))
        expect("packets (one per JSON line)", len(parsed.tm_list), len(lines))
        if not lines:
            raise Mismatch("no telemetry at all")
    except Mismatch as e:
        print(f"{args.downlink}: {e}", file=sys.stderr)
        return 1
    counters = collections.Counter()
    for n, (raw, line) in enumerate(zip(parsed.tm_list, lines)):
        try:
            check_packet(n, bytes(raw), line, json.loads(line), tick_us, counters)
        except Exception as e:  # a decoding error is a mismatch too
            print(f"{args.downlink}/tm.bin packet {n} ({len(raw)} bytes): {type(e).__name__}: {e}", file=sys.stderr)
            print(f"  its line: {line}", file=sys.stderr)
            return 1
    print(f"{args.downlink}/tm.bin: {len(lines)} packets ({len(tm)} bytes) match telemetry.jsonl line for line:")
    print("  CCSDS TM, APID 100, unsegmented, sequence counts 0.." f"{len(lines) - 1}, PUS-C, CRC-16 verified")
    for (service, subtype), count in sorted(counters.items()):
        print(f"  TM[{service},{subtype}]: {count} packets, message type counter 0..{count - 1}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
