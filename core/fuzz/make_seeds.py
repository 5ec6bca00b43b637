"""Write the named seeds of the fuzz corpora: the paper's move (Table I, 4 kHz) for the planner
and the sampler, in the byte layout the targets read (see fuzz_plan.c, plan_inputs.h).

The rest of each corpus (files named by their SHA-1) is what libFuzzer kept from earlier runs,
merged down to the inputs that reach new code (scripts/fuzz.sh merge). Run from anywhere:

    python3 core/fuzz/make_seeds.py
"""

from pathlib import Path

HERE = Path(__file__).resolve().parent


def u8(v):
    return bytes([v & 0xFF])


def u16(v):
    return int(v).to_bytes(2, "little")


def decimal(m, e, e_lo):
    """decimal() of plan_inputs.h: m = 1 + u16 % 1000, e = e_lo + u8 % range."""
    return u16(m - 1) + u8(e - e_lo)


def paper_limits(order):
    """from_decimals: order, ts, distance, sign, v, a, j, d."""
    return (u8(order - 2) + decimal(250, -6, -9) + decimal(80, -3, -12) + u8(0)
            + decimal(500, -3, -6) + decimal(10, 0, -5) + decimal(2, 3, -4) + decimal(1, 6, -3))


def u64(v):
    return int(v).to_bytes(8, "little")


def from_state(sel, k, rest=b""):
    """check_from's input after a plan with no picked samples and the scale's four bytes:
    sel (0 a sample of the plan, 1 the same with lowered bounds, 2 bound-scaled, 3 any
    doubles), the sample k (check_from reads k + 2), then rest (lowered bounds, stop bit,
    target selector, ...)."""
    return u8(0) + bytes(4) + u8(sel) + (u64(k + 2) if sel <= 1 else b"") + rest


def main():
    seeds = {
        # planner: mode 5 (decimals); then 16 fuzzer-chosen samples, a sampler run from each
        "plan/paper-move-4th": u8(5) + paper_limits(4) + u8(16) + bytes(range(200)),
        "plan/paper-move-3rd": u8(5) + paper_limits(3) + u8(4) + bytes(64),
        "plan/paper-move-2nd": u8(5) + paper_limits(2) + u8(4) + bytes(64),
        # every field NaN (mode 7, selector 4): refused, the plan unchanged
        "plan/all-nan": u8(7) + u8(4) * 6,
        # plans from a state of the paper's move at sample 434 (its middle): a retarget to
        # 0.03 m (target = start + 0.08 m * (4 u - 2), u = 30720 / 65535), a stop, the same
        # move under bounds lowered to about half, and a NaN state (refused)
        "plan/paper-retarget-4th": u8(5) + paper_limits(4) + from_state(0, 434, u8(0) + u8(2) + u16(30720)),
        "plan/paper-stop-4th": u8(5) + paper_limits(4) + from_state(0, 434, u8(1) + u8(0)),
        # (from_decimals reads no snap bound at 3rd order: its three bytes left out)
        "plan/paper-stop-3rd": u8(5) + paper_limits(3)[:-3] + from_state(0, 300, u8(1) + u8(0)),
        "plan/paper-lowered-4th": u8(5) + paper_limits(4) + from_state(1, 434, u16(30000) * 4 + u8(0) + u8(0)),
        "plan/from-nan-state": u8(5) + paper_limits(4) + from_state(3, 0, u8(4) * 4 + u8(0) + u8(0)),
        # sampler: even first byte = decimals; no scale (1); start 4 samples before the move
        # (selector 2: -u16); then 40 operations, blocks and steps
        "sampler/paper-move": u8(0) + paper_limits(4) + u8(1) + u8(2) + u8(0) + u16(4)
        + u8(40) + bytes([(i * 37) & 0xFF for i in range(120)]),
    }
    for name, data in seeds.items():
        path = HERE / "corpus" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        print(f"{path.relative_to(HERE)}: {len(data)} bytes")


if __name__ == "__main__":
    main()
