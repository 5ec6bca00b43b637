"""Compare the M4F self-test's output with the host's, write report.json and the table of
docs/embedded.md (core/embedded/m4f/run.sh runs this; standard library only).

Usage: report.py BUILD_DIR TARGET_EXIT_CODE DOC
"""
import json
import re
import struct
import sys
from pathlib import Path

MHZ = 168.0           # the M4F's clock the table is for
CYCLE_HZ = 20e3       # the servo rate
CPI = (1.0, 1.5)      # cycles per instruction assumed: the range (see the table's notes)
BEGIN, END = "<!-- m4f:begin (written by make test-embedded) -->", "<!-- m4f:end -->"


def outputs(lines):
    return [l for l in lines if l.split(" ", 1)[0] in ("case", "s", "plan")]


def first_difference(target, host):
    for i, (a, b) in enumerate(zip(target, host)):
        if a != b:
            def floats(line):
                vals = []
                for w in line.split()[1:]:
                    if re.fullmatch(r"[0-9a-f]{8}", w):
                        vals.append(struct.unpack("<f", bytes.fromhex(w)[::-1])[0])
                    elif re.fullmatch(r"[0-9a-f]{16}", w):
                        vals.append(struct.unpack("<d", bytes.fromhex(w)[::-1])[0])
                return vals
            return i, a, b, floats(a), floats(b)
    return len(target), None, None, [], []


def main(build, target_rc, doc):
    build = Path(build)
    target = (build / "m4f-target.txt").read_text().splitlines()
    host = (build / "m4f-host.txt").read_text().splitlines()
    t_out, h_out = outputs(target), outputs(host)
    identical = t_out == h_out and len(t_out) > 0
    ins, plans, sizes, exact = {}, {}, {}, True
    for line in target:
        w = line.split()
        if w[:1] == ["instructions"] and w[1] == "sf_plan_compute":
            plans.setdefault(int(w[3]), {})[w[2]] = int(w[4])
        elif w[:1] == ["instructions"]:
            ins[w[1]] = {"min": int(w[2]), "median": int(w[3]), "max": int(w[4])}
        elif w[:1] == ["bytes"]:
            sizes = {w[i]: int(w[i + 1]) for i in range(1, len(w), 2)}
        elif w[:1] == ["exact_counts"]:
            exact = exact and w[1] == "1"
    for order, cases in plans.items():
        v = sorted(cases.values())
        ins[f"sf_plan_compute_order{order}"] = {"min": v[0], "median": v[len(v) // 2], "max": v[-1],
                                               "cases": cases}
    report = {"board": "mps2-an386", "identical": identical, "instructions": ins, "exact_counts": exact,
              "ram_bytes": sizes, "target_exit_code": int(target_rc),
              "method": "QEMU -icount shift=10: 1024 ns per instruction; CMSDK APB timer 0 at 25 MHz, "
                        "25.6 ticks per instruction; less the empty measurement"}
    (build / "report.json").write_text(json.dumps(report, indent=2) + "\n")

    cycle = MHZ * 1e6 / CYCLE_HZ
    rows = ["| call (single precision; the planner in double) | min | median | max | max at "
            f"{MHZ:g} MHz, CPI {CPI[0]:g}-{CPI[1]:g} | share of a {CYCLE_HZ / 1e3:g} kHz cycle |",
            "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for name in ("sf_sampler_step", "sf_ff_step", "sf_sampler_step+sf_ff_step", "sf_loop_step"):
        if name in ins:
            s = ins[name]
            rows.append(f"| `{name}` | {s['min']} | {s['median']} | {s['max']} | "
                        f"{s['max'] * CPI[0] / MHZ:.2f}-{s['max'] * CPI[1] / MHZ:.2f} us | "
                        f"{100 * s['max'] * CPI[0] / cycle:.1f}-{100 * s['max'] * CPI[1] / cycle:.1f} % |")
    for order in sorted(plans):
        for case, n in plans[order].items():
            ms = (n * CPI[0] / (MHZ * 1e3), n * CPI[1] / (MHZ * 1e3))
            verdict = "over 1 ms" if ms[0] > 1 else ("within 1 ms" if ms[1] <= 1 else "about 1 ms")
            rows.append(f"| `sf_plan_compute`, {case}, order {order} | | {n} | | {ms[0]:.2f}-{ms[1]:.2f} ms | "
                        f"{verdict} |")
    ram = ", ".join(f"`{k}` {v} B" for k, v in sizes.items())
    table = "\n".join(rows) + (f"\n\nRAM per object (single precision, `sizeof`): {ram}.\n" if ram else "\n")
    table += (f"\nOutputs of the target and the host, bit for bit: **{'identical' if identical else 'DIFFERENT'}** "
              f"({len(t_out)} lines: every sample's setpoint, both Fig. 8 filters, the loop's error and force; "
              "every planner field).\n")
    doc = Path(doc)
    text = doc.read_text()
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        new = head + BEGIN + "\n" + table + END + tail
        if new != text:
            doc.write_text(new)
    print(f"m4f self-test on {report['board']}: target exit code {target_rc}; outputs "
          f"{'bit-identical to the host' if identical else 'DIFFER from the host'} ({len(t_out)} lines); "
          f"counts {'exact' if exact else 'NOT exact'}")
    print(table)
    if not identical:
        i, a, b, fa, fb = first_difference(t_out, h_out)
        print(f"first difference, line {i}:\n  target {a}\n  host   {b}\n  target {fa}\n  host   {fb}")
    return 0 if identical and exact and int(target_rc) == 0 else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
