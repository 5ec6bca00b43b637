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


def breakdown(build, entry, functions, calls_of):
    """Instructions of one call of the function ``entry``, by the (inlined) function of the
    source they come from: the trace's instructions inside ``functions`` (the symbols of the
    call and its callees) from one entry to the next, the call chosen by ``calls_of`` from all
    of them. None without a trace."""
    import collections
    import subprocess

    log = build / "m4f-trace.log"
    if not log.exists():
        return None
    elf = build / "m4f-selftest.elf"
    sym = subprocess.run(["arm-none-eabi-nm", "-S", str(elf)], capture_output=True, text=True).stdout
    spans = [(int(w[0], 16), int(w[0], 16) + int(w[1], 16), w[3]) for w in (l.split() for l in sym.splitlines())
             if len(w) == 4 and w[3] in functions]
    start = next(int(l.split()[0], 16) for l in sym.splitlines() if l.split()[-1] == entry)
    # the planner part (its own, renamed, copies of the static functions share their names)
    # comes after the case: the trace is read up to its start
    stop = next(int(l.split()[0], 16) for l in sym.splitlines() if l.split()[-1] == "dbl_run_plan")
    calls, cur = [], None
    pattern = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    with open(log) as fh:
        for line in fh:
            m = pattern.search(line)
            if not m:
                continue
            pc = int(m.group(1), 16)
            if pc == stop:
                break
            if not any(a <= pc < b for a, b, _ in spans):
                continue
            if pc == start:
                if cur:
                    calls.append(cur)
                cur = []
            if cur is not None:
                cur.append(pc)
    if cur:
        calls.append(cur)
    if not calls:
        return None
    call = calls_of(calls)
    uniq = sorted(set(call))
    out = subprocess.run(["arm-none-eabi-addr2line", "-f", "-e", str(elf)] + [hex(a) for a in uniq],
                         capture_output=True, text=True).stdout.splitlines()
    # the symbol holding each address, or the inlined helper addr2line names there (only an
    # sf__ helper: addresses that the linker's discarded sections also claim in the debug
    # information can otherwise come back with another function's name)
    holder = {a: next(f for lo, hi, f in spans if lo <= a < hi) for a in uniq}
    name = {a: out[2 * i] if out[2 * i].startswith("sf__") else holder[a] for i, a in enumerate(uniq)}
    return len(call), collections.Counter(name[a] for a in call).most_common()


PARTS = {  # what each inlined function of the per-sample path does
    "sf__ff_integrate": "block I: a[k] as an integer of 2^-70 m/s^2, V += A, P += V[k] + V[k+1] (128 and 192 bits)",
    "sf__ff_position": "block I's position out: the 192-bit P in sign and magnitude",
    "sf__ff_velocity": "block I's velocity out: the 128-bit V in sign and magnitude",
    "sf__ff_pair": "two 64-bit words to float (32-bit conversions, 2 multiplies and adds)",
    "sf__from_u64": "a word to float (32-bit conversion when below 2^32)",
    "sf_ff_step_jerk": "the differences (snap, jerk), the force's terms, delay lines and state",
    "sf_sampler_step": "the sampler's phase cursor (64-bit sample index)",
    "sf_plan_eval_phase": "the phase's case (rest, first half, mirrored second half)",
    "eval_poly": "the phase's polynomials: 5 signals in Horner form (3 divisions)",
    "sf__from_i64": "the sample offset to float (32-bit conversion)",
}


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
    parts = []
    ff = breakdown(build, "sf_ff_step_jerk", {"sf_ff_step_jerk"}, lambda calls: max(calls, key=len))
    sm = breakdown(build, "sf_sampler_step", {"sf_sampler_step", "sf_plan_eval_phase", "eval_poly"},
                   lambda calls: max(calls, key=len))
    for title, res in (("`sf_ff_step` (its worst sample; the difference source)", ff),
                       ("`sf_sampler_step` (its worst sample)", sm)):
        if res is None:
            continue
        total, by = res
        parts.append(f"\n{title}: {total} instructions inside the functions, by part of the source "
                     "(inlined functions; the call itself and its argument moves aside):\n")
        parts.append("| part | instructions | what it does |\n| --- | ---: | --- |")
        parts.extend(f"| `{n}` | {k} | {PARTS.get(n, '')} |" for n, k in by)
    if parts:
        table += "\n" + "\n".join(parts) + "\n"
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
