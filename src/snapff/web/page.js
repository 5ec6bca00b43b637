// snapff page: the tuning bench. Every number is computed here, in this page, by snapff's C core
// compiled to WebAssembly (web/snapff_page.c calls it); this script only reads the inputs,
// checks them against the axis file's ranges (snapff.config.RULES) with snapff's own message
// templates (snapff.messages), both handed over by `snapff page`, draws and formats.
"use strict";

(function () {
  const AXIS = JSON.parse(document.getElementById("axis-data").textContent);
  const MAX_MODES = AXIS.core.max_modes;   // web/page_limits.h, by way of page.py (checked at start-up)
  // web/snapff_page.c's input and output layouts (checked against its counts at start-up)
  const B = 3 + 3 * MAX_MODES;   // the first input after the modes' frequencies, dampings and gains
  const IN = {
    TS: 0, MASS: 1, N_MODES: 2, MODE_FREQ: 3, MODE_DAMP: 3 + MAX_MODES, MODE_GAIN: 3 + 2 * MAX_MODES,
    DISTANCE: B, V_MAX: B + 1, A_MAX: B + 2, J_MAX: B + 3, D_MAX: B + 4, PRE: B + 5, POST: B + 6,
    CROSSOVER: B + 7, LEAD: B + 8, LOWPASS_HZ: B + 9, LOWPASS_DAMPING: B + 10, MAX_SENS: B + 11,
    KIND: B + 12, SNAP_SOURCE: B + 13, FF_MASS: B + 14, FF_SNAP_GAIN: B + 15,
    MASS_SCALE: B + 16, FREQ_SCALE: B + 17, DAMPING_SCALE: B + 18,
    NOISE: B + 19, SEED: B + 20, DELAY: B + 21, QUANTUM: B + 22, FORCE_LIMIT: B + 23,
    FR_COULOMB: B + 24, FR_VISCOUS: B + 25, FR_STRIBECK: B + 26, FR_STRIBECK_VELOCITY: B + 27,
    FF_VISCOUS: B + 28, FF_COULOMB: B + 29, FF_JERK_GAIN: B + 30, FF_OFFSET: B + 31, FF_COULOMB_VELOCITY: B + 32,
    SWITCH: B + 33, SWITCH_AT: B + 34, SWITCH_TARGET: B + 35,
    COUNT: B + 36,
  };
  const OUT = {
    STAGE: 0, CORE_STATUS: 1, SAMPLES: 2, MOVE_SAMPLES: 3, ORDER: 4, PRE: 5, GAIN: 6,
    SENS_DB: 7, SENS_HZ: 8, MODEL_STABLE: 9, MACHINE_STABLE: 10, DELTA_MODEL: 11,
    DELTA_MACHINE: 12, MACHINE_MASS: 13, SOS: 15, KIND: 25, STRIDE: 7,
    CROSSOVER_HZ: 46, PM_DEG: 47, PM_HZ: 48, GM_DB: 49, GM_HZ: 50, MODEL_RHO: 51, MACHINE_RHO: 52,
    MOTION_SAMPLES: 53, SWITCH_INDEX: 54, SWITCH_SAMPLES: 55, SWITCH_TARGET: 56, SWITCH_OUTSIDE: 57,
    SWITCH_START: 58, COUNT: 62,
  };
  const K = { PEAK_MOTION: 0, PEAK_OPEN_LOOP: 1, PEAK_FORCE: 2, SETTLING: 3, RMS: 4, LAG: 5, MOVE_START: 6 };
  const KINDS = ["none", "acceleration", "snap"];
  const STAGE = {
    OK: 0, INPUT: 1, PLAN: 2, TOO_LONG: 3, MODEL: 4, MACHINE: 5, NYQUIST: 6, UNSTABLE: 7,
    SENSITIVITY: 8, FEEDFORWARD: 9, LOOP: 10, SWITCH: 11, SWITCH_AT: 12,
  };
  const SWITCHES = ["none", "stop", "retarget"];   // the shim's SWITCH_* values, in order

  const $ = (id) => document.getElementById(id);
  let wasm = null;          // the module's exports
  let plots = null;         // {error, force} uPlot charts
  let last = null;          // the last good result (what the plots and numbers show)
  let lastLatency = null;

  // ---- the inputs -----------------------------------------------------------------------
  // id: the page's; toml: the axis file's key it becomes, whose range (AXIS.rules, from
  // snapff.config.RULES) it is checked against; unit: the rule's, unless the page shows the
  // value in another one (noise in nm, the mass as an error in %).
  const sp = AXIS.setpoint, fb = AXIS.feedback, ff = AXIS.feedforward, sim = AXIS.simulation, mc = AXIS.machine;
  const RULES = AXIS.rules, MSG = AXIS.messages;
  const FIELDS = [
    { id: "distance", toml: "setpoint.distance", value: sp.distance },
    { id: "v_max", toml: "setpoint.v_max", value: sp.v_max },
    { id: "a_max", toml: "setpoint.a_max", value: sp.a_max },
    { id: "j_max", toml: "setpoint.j_max", value: sp.j_max },
    { id: "d_max", toml: "setpoint.d_max", value: sp.d_max, optional: true, empty: "none: 3rd order" },
    { id: "crossover_hz", toml: "feedback.crossover_hz", value: fb.crossover_hz, slider: [10, 300, 1] },
    { id: "max_sensitivity_db", toml: "feedback.max_sensitivity_db", value: fb.max_sensitivity_db, optional: true,
      empty: "none" },
    { id: "ff_mass", toml: "feedforward.mass", value: ff.mass },
    { id: "ff_snap_gain", toml: "feedforward.snap_gain", value: ff.snap_gain },
    { id: "ff_viscous", toml: "feedforward.viscous", value: ff.viscous },
    { id: "ff_coulomb", toml: "feedforward.coulomb", value: ff.coulomb },
    { id: "ff_jerk_gain", toml: "feedforward.jerk_gain", value: ff.jerk_gain },
    { id: "ff_offset", toml: "feedforward.offset", value: ff.offset },
    { id: "mass_error", toml: "machine.mass_scale", unit: "%", value: (mc.mass_scale - 1) * 100,
      toRule: (v) => 1 + v / 100, slider: [-20, 20, 0.5] },
    { id: "freq_scale", toml: "machine.freq_scale", value: mc.freq_scale, slider: [0.5, 1.5, 0.01] },
    { id: "damping_scale", toml: "machine.damping_scale", value: mc.damping_scale, slider: [0.25, 5, 0.05] },
    { id: "coulomb", toml: "machine.coulomb", value: mc.coulomb, slider: [0, 10, 0.1] },
    { id: "viscous", toml: "machine.viscous", value: mc.viscous, slider: [0, 100, 1] },
    { id: "noise_nm", toml: "simulation.noise_std", unit: "nm", value: sim.noise_std * 1e9, toRule: (v) => v * 1e-9,
      slider: [0, 5, 0.1] },
  ];
  for (const f of FIELDS) if (f.unit === undefined) f.unit = RULES[f.toml].unit || "";
  const byId = Object.fromEntries(FIELDS.map((f) => [f.id, f]));

  function show(x) { return typeof x === "number" ? fmtRepr(x) : JSON.stringify(x); }
  // Python's repr of a float (shortest round trip), so that messages and the axis file agree
  function fmtRepr(x) {
    if (x === Infinity) return "inf";
    if (x === -Infinity) return "-inf";
    if (Number.isNaN(x)) return "nan";
    let s = String(x);
    if (/e/.test(s)) {
      let [m, e] = s.split("e");
      const sign = e[0] === "-" ? "-" : "+";
      e = e.replace(/^[+-]/, "");
      s = m + "e" + sign + (e.length < 2 ? "0" + e : e);
    } else if (Number.isInteger(x)) {
      s = x.toFixed(1);
    }
    return s;
  }
  // Python's format(x, ".{p}g"): p significant digits, trailing zeros dropped, an exponent
  // (two digits at least) below 1e-4 or from 10^p on
  function pyG(x, p) {
    if (!Number.isFinite(x)) return Number.isNaN(x) ? "nan" : x > 0 ? "inf" : "-inf";
    if (x === 0) return Object.is(x, -0) ? "-0" : "0";
    p = Math.max(p, 1);
    const [mant, ex] = x.toExponential(p - 1).split("e");
    const e = Number(ex);
    const strip = (t) => (t.includes(".") ? t.replace(/0+$/, "").replace(/\.$/, "") : t);
    if (e >= -4 && e < p) return strip(x.toFixed(p - 1 - e));
    return strip(mant) + "e" + (e < 0 ? "-" : "+") + String(Math.abs(e)).padStart(2, "0");
  }
  function fmtG(x) { return pyG(x, 6); } // Python's :g
  // str.format of one of snapff.messages' templates: {name}, {name:g}, {name:.Ng}, {name:.Nf}
  function fill(template, values) {
    return template.replace(/\{(\w+)(?::([^}]*))?\}/g, (_, key, spec) => {
      const x = values[key];
      if (x === undefined) throw new Error(`message field ${key} missing`);
      if (spec === undefined) return typeof x === "number" ? show(x) : String(x);
      const m = /^(?:\.(\d+))?([gf])$/.exec(spec);
      if (!m) throw new Error(`message format {${key}:${spec}} unknown`);
      const p = m[1] === undefined ? 6 : Number(m[1]);
      return m[2] === "f" ? x.toFixed(p) : pyG(x, p);
    });
  }
  const unitText = (u) => (u ? ` [${u}]` : "");
  // snapff.checks.in_range: the same test on the same bounds
  function inRange(v, r) {
    if (Number.isNaN(v) || (!Number.isFinite(v) && !r.allow_inf) || (r.nonzero && v === 0)) return false;
    if (r.lo !== undefined && r.lo !== null && (v < r.lo || (r.lo_open && v === r.lo))) return false;
    if (r.hi !== undefined && r.hi !== null && (v > r.hi || (r.hi_open && v === r.hi))) return false;
    return true;
  }

  // Parse and check one field; returns {value} or {error}, in snapff.checks.check_real's words.
  // A field named by its axis file key (f.toml, its range from RULES), or by its own name and
  // rule (f.name, f.rule: the stop or retarget, which no axis file holds).
  function parseField(f, text) {
    const t = text.trim(), unit = unitText(f.unit), name = f.name || f.toml;
    if (t === "") {
      if (f.optional) return { value: null };
      return { error: fill(MSG.EMPTY, { name, unit }) };
    }
    if (!/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) && !/^[+-]?(inf|infinity|nan)$/i.test(t))
      return { error: fill(MSG.NOT_A_NUMBER, { name, text: t, unit }) };
    const v = /^[+-]?inf/i.test(t) ? (t[0] === "-" ? -Infinity : Infinity) : /nan/i.test(t) ? NaN : Number(t);
    const rule = f.rule || RULES[f.toml];
    if (!Number.isFinite(v) || !inRange(f.toRule ? f.toRule(v) : v, rule)) {
      if (f.id === "mass_error") return { error: fill(MSG.MASS_ERROR, { value: show(v) }) };
      return { error: fill(MSG.OUT_OF_RANGE, { name, value: show(v), allowed: rule.allowed, unit }) };
    }
    if (f.id === "damping_scale") {   // as MachineSpec.plant refuses it
      const worst = Math.max(0, ...AXIS.plant.modes.map((m) => m.damping)) * v;
      if (!(worst < 1)) return { error: fill(MSG.DAMPING_SCALE, { name: f.toml, value: show(v), worst, unit: "" }) };
    }
    return { value: v };
  }

  // ---- the form -------------------------------------------------------------------------
  function buildForm() {
    for (const f of FIELDS) {
      const row = document.querySelector(`[data-field="${f.id}"]`);
      const input = row.querySelector("input.num");
      input.id = f.id;
      input.value = f.value === null || f.value === undefined ? "" : String(f.value);
      if (f.optional) input.placeholder = f.empty;
      input.addEventListener("input", () => { syncSlider(f); update("input:" + f.id); });
      if (f.slider) {
        const s = row.querySelector("input[type=range]");
        [s.min, s.max, s.step] = f.slider.map(String);
        s.value = String(f.value);
        s.addEventListener("input", () => { input.value = s.value; update("slider:" + f.id); });
      }
    }
    $("kind").value = ff.kind;
    $("kind").addEventListener("change", () => update("kind"));
    $("switch").value = "none";
    $("switch").addEventListener("change", () => { syncSwitch(); update("switch"); });
    for (const id of ["switch_ms", "switch_target"]) $(id).addEventListener("input", () => update("input:" + id));
    syncSwitch();
    $("ff-model").addEventListener("click", () => setDesigned("model"));
    $("ff-machine").addEventListener("click", () => setDesigned("machine"));
    $("copy-toml").addEventListener("click", openToml);
    $("toml-close").addEventListener("click", () => { $("toml-panel").hidden = true; });
    $("toml-copy").addEventListener("click", copyToml);
    $("reset").addEventListener("click", () => {
      for (const f of FIELDS) {
        $(f.id).value = f.value === null || f.value === undefined ? "" : String(f.value);
        syncSlider(f);
      }
      $("kind").value = ff.kind;
      $("switch").value = "none";
      $("switch_ms").value = switchDefaults.ms;
      $("switch_target").value = switchDefaults.target;
      syncSwitch();
      update("reset");
    });
  }
  function syncSlider(f) {
    if (!f.slider) return;
    const v = Number($(f.id).value);
    if (Number.isFinite(v)) document.querySelector(`[data-field="${f.id}"] input[type=range]`).value = String(v);
  }
  function setDesigned(which) {
    if (!last) return;
    const m = which === "model" ? AXIS.plant.mass : last.machineMass;
    const d = which === "model" ? last.deltaModel : last.deltaMachine;
    $("ff_mass").value = String(m);
    $("ff_snap_gain").value = String(d);
    update("designed:" + which);
  }

  // ---- the stop or retarget -----------------------------------------------------------------
  // At a time of the move [ms from its start], rounded to the nearest sample k, the running
  // move's state at k (the core's sf_sampler_state) is planned on with the move's own bounds:
  // to rest wherever a stop ends (sf_plan_stop), or to rest at a new target (sf_plan_from, an
  // absolute position: the move starts at 0). The sampler switches there (sf_sampler_retarget)
  // and the feedforward and the loop run on through the switch. The time's upper bound, the
  // switch must be a sample inside the move, 1 .. its samples - 1 (as Profile.retarget and
  // snapff simulate --retarget take it); the move's samples are the planner's, so the shim
  // checks the range (STAGE.SWITCH_AT) and the message gives it in ms.
  const SWITCH_FIELDS = {
    switch_ms: { id: "switch_ms", name: "retarget at", unit: "ms", rule: { allowed: "finite" } },
    switch_target: { id: "switch_target", name: "new target", unit: "m", rule: { allowed: "finite" } },
  };
  const switchSample = (ms) => Math.round(ms * 1e-3 / AXIS.ts);
  const switchName = (kind) => (kind === "stop" ? "stop at" : "retarget at");
  let switchDefaults = { ms: "", target: String(sp.distance / 4) };   // the time: half the move, at load

  function parseSwitch(v, errors) {
    v.switch = $("switch").value;
    v.switch_ms = null;
    v.switch_target = null;
    if (!SWITCHES.includes(v.switch)) {
      errors.switch = `switch = '${v.switch}' is not one of ${SWITCHES.join(", ")}`;
      return;
    }
    if (v.switch === "none") return;
    const at = SWITCH_FIELDS.switch_ms;
    at.name = switchName(v.switch);
    const t = parseField(at, $("switch_ms").value);
    if (t.error) errors.switch_ms = t.error; else v.switch_ms = t.value;
    if (v.switch !== "retarget") return;
    const x = parseField(SWITCH_FIELDS.switch_target, $("switch_target").value);
    if (x.error) errors.switch_target = x.error; else v.switch_target = x.value;
  }
  // the fields a switch does not use are greyed out
  function syncSwitch() {
    const kind = $("switch").value;
    $("switch_ms").disabled = kind === "none";
    $("switch_target").disabled = kind !== "retarget";
  }

  // ---- a run ---------------------------------------------------------------------------
  function settingsFromForm() {
    const errors = {};
    const v = {};
    for (const f of FIELDS) {
      const r = parseField(f, $(f.id).value);
      if (r.error) errors[f.id] = r.error; else v[f.id] = r.value;
    }
    v.kind = $("kind").value;
    if (!KINDS.includes(v.kind)) errors.kind = `feedforward.kind = '${v.kind}' is not one of ${KINDS.join(", ")}`;
    parseSwitch(v, errors);
    if (!errors.freq_scale) {  // as ModalPlant refuses it: each mode's k / w^2 a finite number
      for (const m of AXIS.plant.modes) {
        const w = 2 * Math.PI * m.freq_hz * v.freq_scale;
        if (!(w * w > 0 && Number.isFinite(m.gain / (w * w)))) {
          errors.freq_scale = fill(MSG.MODE_COMPLIANCE, { name: "machine.freq_scale", value: show(v.freq_scale),
            freq: m.freq_hz * v.freq_scale, unit: "" });
          break;
        }
      }
    }
    const nyq = 0.5 / AXIS.ts;
    if (!errors.crossover_hz && !(v.crossover_hz < nyq))
      errors.crossover_hz = fill(MSG.NYQUIST, { name: "feedback.crossover_hz", freq: v.crossover_hz, nyq, ts: AXIS.ts });
    if (!errors.crossover_hz && fb.lowpass_hz === null && !(5 * v.crossover_hz < nyq))
      errors.crossover_hz = fill(MSG.DEFAULT_LOWPASS, { freq: 5 * v.crossover_hz, nyq, ts: AXIS.ts });
    return { v, errors };
  }

  function writeInputs(v) {
    const a = new Float64Array(wasm.memory.buffer, wasm.page_input(), IN.COUNT);
    const modes = AXIS.plant.modes;
    a.fill(0);
    a[IN.TS] = AXIS.ts;
    a[IN.MASS] = AXIS.plant.mass;
    a[IN.N_MODES] = modes.length;
    modes.forEach((m, i) => { a[IN.MODE_FREQ + i] = m.freq_hz; a[IN.MODE_DAMP + i] = m.damping; a[IN.MODE_GAIN + i] = m.gain; });
    a[IN.DISTANCE] = v.distance; a[IN.V_MAX] = v.v_max; a[IN.A_MAX] = v.a_max; a[IN.J_MAX] = v.j_max;
    a[IN.D_MAX] = v.d_max === null ? Infinity : v.d_max;
    a[IN.PRE] = sp.pre_samples; a[IN.POST] = sp.post_samples;
    a[IN.CROSSOVER] = v.crossover_hz; a[IN.LEAD] = fb.lead_ratio;
    a[IN.LOWPASS_HZ] = fb.lowpass_hz === null ? 5 * v.crossover_hz : fb.lowpass_hz;
    a[IN.LOWPASS_DAMPING] = fb.lowpass_damping;
    a[IN.MAX_SENS] = v.max_sensitivity_db === null ? NaN : v.max_sensitivity_db;
    a[IN.KIND] = KINDS.indexOf(v.kind);
    a[IN.SNAP_SOURCE] = ff.snap_source === "exact" ? 1 : 0;
    a[IN.FF_MASS] = v.ff_mass; a[IN.FF_SNAP_GAIN] = v.ff_snap_gain;
    a[IN.MASS_SCALE] = massScale(v); a[IN.FREQ_SCALE] = v.freq_scale; a[IN.DAMPING_SCALE] = v.damping_scale;
    a[IN.NOISE] = noiseStd(v); a[IN.SEED] = sim.seed === null ? 0 : sim.seed;
    a[IN.DELAY] = sim.delay; a[IN.QUANTUM] = sim.quantization === null ? 0 : sim.quantization;
    a[IN.FORCE_LIMIT] = sim.force_limit === null ? Infinity : sim.force_limit;
    a[IN.FR_COULOMB] = v.coulomb; a[IN.FR_VISCOUS] = v.viscous;
    a[IN.FR_STRIBECK] = mc.stribeck; a[IN.FR_STRIBECK_VELOCITY] = mc.stribeck_velocity === null ? 0 : mc.stribeck_velocity;
    a[IN.FF_VISCOUS] = v.ff_viscous; a[IN.FF_COULOMB] = v.ff_coulomb;
    a[IN.FF_JERK_GAIN] = v.ff_jerk_gain; a[IN.FF_OFFSET] = v.ff_offset;
    a[IN.FF_COULOMB_VELOCITY] = ff.coulomb_velocity;
    a[IN.SWITCH] = SWITCHES.indexOf(v.switch);
    a[IN.SWITCH_AT] = v.switch === "none" ? 0 : switchSample(v.switch_ms);
    a[IN.SWITCH_TARGET] = v.switch === "retarget" ? v.switch_target : 0;
  }
  const massScale = (v) => 1 + v.mass_error / 100;
  const noiseStd = (v) => v.noise_nm * 1e-9;

  function cString(p) {  // a C string of the module's memory
    const bytes = new Uint8Array(wasm.memory.buffer, p);
    let n = 0;
    while (bytes[n] !== 0 && n < 200) n++;
    return new TextDecoder().decode(bytes.subarray(0, n));
  }
  // the core's own text and name of a status (status.h), not a copy of them here
  const coreText = (status) => `${cString(wasm.page_status_text(status))} (${cString(wasm.page_status_name(status))})`;

  // The stage where the core (or the design) refused, as a message beside one field.
  function stageError(stage, o, v) {
    const st = o[OUT.CORE_STATUS];
    switch (stage) {
      case STAGE.PLAN: return ["distance", `the planner refused the move: ${coreText(st)}` +
        (st === -1 ? ": it would take more than 2^52 samples" : ": ts and these bounds give a profile double precision cannot hold")];
      case STAGE.SWITCH_AT: {
        const tsMs = AXIS.ts * 1e3, last = o[OUT.MOVE_SAMPLES] - 1;
        return ["switch_ms", fill(MSG.OUT_OF_RANGE, { name: switchName(v.switch), value: show(v.switch_ms),
          allowed: `finite and >= ${fmtG(0.5 * tsMs)} and < ${fmtG((last + 0.5) * tsMs)}`, unit: " [ms]" }) +
          ` (the time is rounded to the nearest sample of ${fmtG(tsMs)} ms; the switch is one inside the move, 1 .. ${last})`];
      }
      case STAGE.SWITCH: {
        const what = v.switch === "stop" ? "stop" : `retarget to ${show(v.switch_target)} m`;
        const why = st === -1 ? ": it would take more than 2^52 samples" : st === -4
          ? ": from the move's state there a bound would be passed whatever the top derivative does" : "";
        return [v.switch === "stop" ? "switch_ms" : "switch_target",
          `the planner refused the ${what} at sample ${switchSample(v.switch_ms)}: ${coreText(st)}${why}`];
      }
      case STAGE.TOO_LONG:
        if (v.switch !== "none" && o[OUT.MOTION_SAMPLES] > o[OUT.MOVE_SAMPLES])
          return [v.switch === "stop" ? "switch_ms" : "switch_target", `the move with the ${v.switch} and its rest takes ` +
            `${o[OUT.MOTION_SAMPLES] + sp.pre_samples + sp.post_samples + 1} samples; this page simulates at most ` +
            `${wasm.page_max_samples()} (a nearer target)`];
        return ["distance", `the move with its rest takes ${o[OUT.SAMPLES] || (o[OUT.MOVE_SAMPLES] + sp.pre_samples + sp.post_samples + 1)} samples; this page simulates at most ${wasm.page_max_samples()} (shorten the move or raise the bounds)`];
      case STAGE.MODEL: return ["ff_mass", `the core could not discretise the model: ${coreText(st)}`];
      case STAGE.MACHINE: return ["freq_scale", `the core could not discretise the machine: ${coreText(st)}`];
      case STAGE.NYQUIST: return ["crossover_hz", fill(MSG.NYQUIST_LOWPASS, { name: "feedback.lowpass_hz",
        freq: fb.lowpass_hz === null ? 5 * v.crossover_hz : fb.lowpass_hz, nyq: 0.5 / AXIS.ts, ts: AXIS.ts })];
      case STAGE.UNSTABLE: return ["crossover_hz", fill(MSG.UNSTABLE, { fc: v.crossover_hz, rho: o[OUT.MODEL_RHO] })];
      case STAGE.SENSITIVITY: return ["crossover_hz", fill(MSG.SENSITIVITY, { db: o[OUT.SENS_DB], hz: o[OUT.SENS_HZ],
        limit: v.max_sensitivity_db })];
      case STAGE.FEEDFORWARD: return ["ff_mass", `the core refused the feedforward: ${coreText(st)}`];
      case STAGE.LOOP: return ["crossover_hz", `the core refused the loop: ${coreText(st)}`];
      default: return ["distance", `the page's run stopped at stage ${stage}: ${coreText(st)}`];
    }
  }

  function run(v) {
    writeInputs(v);
    const stage = wasm.page_run();
    const o = new Float64Array(wasm.memory.buffer, wasm.page_output(), OUT.COUNT).slice();
    if (stage !== STAGE.OK) return { stage, o };
    const n = o[OUT.SAMPLES], pre = o[OUT.PRE];
    const arr = (ptr) => new Float64Array(wasm.memory.buffer, ptr, n);
    const t = new Float64Array(n);
    for (let k = 0; k < n; k++) t[k] = (k - pre) * AXIS.ts * 1e3;
    const sel = KINDS.indexOf(v.kind);
    const scaled = (p, c) => { const a = arr(p), b = new Float64Array(n); for (let k = 0; k < n; k++) b[k] = a[k] * c; return b; };
    const nm = (p) => scaled(p, 1e9), mm = (p) => scaled(p, 1e3);
    const kinds = KINDS.map((_, i) => {
      const b = OUT.KIND + i * OUT.STRIDE;
      return {
        peakMotion: o[b + K.PEAK_MOTION], peakOpenLoop: o[b + K.PEAK_OPEN_LOOP], peakForce: o[b + K.PEAK_FORCE],
        settling: o[b + K.SETTLING] < 0 ? null : o[b + K.SETTLING], rms: o[b + K.RMS],
      };
    });
    return {
      stage, o, v, kinds, sel,
      samples: n, moveSamples: o[OUT.MOVE_SAMPLES], order: o[OUT.ORDER],
      gain: o[OUT.GAIN], sensDb: o[OUT.SENS_DB], sensHz: o[OUT.SENS_HZ],
      machineStable: o[OUT.MACHINE_STABLE] === 1,
      crossoverHz: o[OUT.CROSSOVER_HZ], pmDeg: o[OUT.PM_DEG], pmHz: o[OUT.PM_HZ], gmDb: o[OUT.GM_DB], gmHz: o[OUT.GM_HZ],
      modelRho: o[OUT.MODEL_RHO], machineRho: o[OUT.MACHINE_RHO],
      deltaModel: o[OUT.DELTA_MODEL], deltaMachine: o[OUT.DELTA_MACHINE], machineMass: o[OUT.MACHINE_MASS],
      motionSamples: o[OUT.MOTION_SAMPLES],
      switch: v.switch === "none" ? null : {
        kind: v.switch, sample: o[OUT.SWITCH_INDEX] - pre, index: o[OUT.SWITCH_INDEX], samples: o[OUT.SWITCH_SAMPLES],
        target: o[OUT.SWITCH_TARGET], outside: o[OUT.SWITCH_OUTSIDE],
        start: Array.from(o.slice(OUT.SWITCH_START, OUT.SWITCH_START + 4)),
      },
      series: {
        t, errAcc: nm(wasm.page_error(1)), errSnap: nm(wasm.page_error(2)), errNone: nm(wasm.page_error(0)),
        control: arr(wasm.page_control(sel)).slice(), force: arr(wasm.page_force(sel)).slice(),
        setpoint: mm(wasm.page_setpoint()),
        original: v.switch === "none" ? new Float64Array(0) : mm(wasm.page_original()),   // the shim's, with a switch
      },
      // in SI units, as the core wrote them (for the tests, window.snapffPage.signals)
      raw: { setpoint: arr(wasm.page_setpoint()).slice(), error: [0, 1, 2].map((i) => arr(wasm.page_error(i)).slice()) },
    };
  }

  // A result the page would show as NaN or Infinity (absurd but finite inputs overflow the
  // arithmetic: a designed m or delta of 1e308, mode frequencies scaled by 1e-300) is refused
  // like an input: [field, message], blaming the setting farthest (by orders of magnitude)
  // from the axis file's; null when every number shown is finite. The margins' infinities
  // (no crossover) are not results but "none", and shown as such.
  function notFinite(r, v) {
    const numbers = [r.sensDb, r.sensHz, r.modelRho, r.machineRho, r.deltaModel, r.deltaMachine, r.machineMass,
      r.gain, ...r.kinds.flatMap((q) => [q.peakMotion, q.peakOpenLoop, q.peakForce, q.rms,
        q.settling === null ? 0 : q.settling])];
    let finite = numbers.every(Number.isFinite);
    for (const a of Object.values(r.series)) {
      if (!finite) break;
      for (let k = 0; k < a.length; k++) if (!Number.isFinite(a[k])) { finite = false; break; }
    }
    if (finite) return null;
    let worst = null, score = -1;
    for (const f of FIELDS) {
      const x = v[f.id], ref = f.value;
      if (typeof x !== "number" || typeof ref !== "number" || !Number.isFinite(x)) continue;
      const s = x === ref ? 0 : Math.abs(Math.log10(Math.abs(x) || 1e-320) - Math.log10(Math.abs(ref) || 1e-320));
      if (s > score) { score = s; worst = f; }
    }
    worst = worst || byId.ff_mass;
    return [worst.id, fill(MSG.OVERFLOW, { name: worst.toml, value: show(v[worst.id]), unit: unitText(worst.unit) })];
  }

  function update(reason) {
    const t0 = performance.now();
    try {
      const { v, errors } = settingsFromForm();
      let result = null;
      if (Object.keys(errors).length === 0) {
        result = run(v);
        if (result.stage !== STAGE.OK) {
          const [field, msg] = stageError(result.stage, result.o, v);
          errors[field] = msg;
        } else {
          const bad = notFinite(result, v);
          if (bad) errors[bad[0]] = bad[1];
        }
      }
      showErrors(errors);
      if (Object.keys(errors).length === 0) {
        last = result;
        draw(result);
        showNumbers(result);
        document.body.classList.remove("stale");
      } else {
        document.body.classList.add("stale");
      }
      const ms = performance.now() - t0;
      lastLatency = ms;
      $("status").textContent = (Object.keys(errors).length ? "input refused (showing the last good result); " : "") +
        `updated in ${ms.toFixed(1)} ms (${reason})`;
      document.body.dataset.updates = String(Number(document.body.dataset.updates || 0) + 1);
    } catch (e) {
      // not for the console: the page says what went wrong and keeps the last result
      $("status").textContent = `internal error: ${e && e.message ? e.message : e}`;
      document.body.dataset.internalError = String(e && e.message ? e.message : e);
    }
  }

  function showErrors(errors) {
    for (const row of document.querySelectorAll("[data-field]")) {
      const msg = errors[row.dataset.field];
      const box = row.querySelector(".msg");
      box.textContent = msg || "";
      box.hidden = !msg;
      row.classList.toggle("bad", Boolean(msg));
    }
  }

  // ---- numbers ---------------------------------------------------------------------------
  function setNum(id, value, text) {
    const el = $(id);
    el.textContent = text;
    el.dataset.value = value === null ? "none" : String(value);
  }
  const nmText = (x) => (x >= 1e-3 ? `${(x * 1e3).toPrecision(4)} mm` : x >= 1e-6 ? `${(x * 1e6).toPrecision(4)} µm`
    : `${(x * 1e9).toPrecision(4)} nm`);
  const msText = (x) => (x === null ? "does not settle" : `${(x * 1e3).toFixed(2)} ms`);

  function showNumbers(r) {
    const s = r.kinds[r.sel], acc = r.kinds[1], snap = r.kinds[2];
    const msOf = (k) => (k * AXIS.ts * 1e3).toFixed(2);
    setNum("n-samples", r.motionSamples, `${r.motionSamples}`);
    $("n-samples-sub").textContent = `${msOf(r.motionSamples)} ms, order ${r.order}; ` +
      (r.switch ? `with the ${r.switch.kind} (the move alone ${r.moveSamples}); ` : "") + `${r.samples} simulated`;
    showSwitch(r, msOf);
    setNum("n-peak", s.peakMotion, nmText(s.peakMotion));
    $("n-peak-sub").textContent = `${r.v.kind} feedforward; open loop ${nmText(s.peakOpenLoop)}`;
    setNum("n-settling", s.settling, msText(s.settling));
    $("n-settling-sub").textContent = `to 10 nm after the move, ${r.v.kind}`;
    const ratio = acc.peakMotion / snap.peakMotion;
    setNum("n-ratio", ratio, `${ratio.toPrecision(3)}×`);
    $("n-ratio-sub").textContent = `acceleration ${nmText(acc.peakMotion)} / snap ${nmText(snap.peakMotion)}`;
    setNum("n-delta", r.deltaModel, `${r.deltaModel.toExponential(3)}`);
    $("n-delta-sub").textContent = `kg s², on the model; the machine's ${r.deltaMachine.toExponential(3)} kg s²`;
    setNum("n-sens", r.sensDb, `${r.sensDb.toFixed(2)} dB`);
    $("n-sens-sub").textContent = `at ${r.sensHz.toFixed(1)} Hz, on the model; machine loop ${r.machineStable ? "stable" : "UNSTABLE"}`;
    // margins of the model's loop (loop_margins); inf: no crossing of that kind
    const deg = (x) => (Number.isFinite(x) ? `${x.toFixed(1)}°` : "∞");
    const db = (x) => (Number.isFinite(x) ? `${x.toFixed(1)} dB` : "∞");
    setNum("n-margins", r.pmDeg, deg(r.pmDeg));
    $("n-margins").dataset.gm = String(r.gmDb);
    $("n-margins-sub").textContent = (Number.isFinite(r.pmDeg)
      ? `at ${r.pmHz.toFixed(1)} Hz (crossover ${r.crossoverHz.toFixed(2)} Hz)` : "no crossover of |L| = 1 on the grid") +
      "; gain margin " +
      (Number.isFinite(r.gmDb) ? `${db(r.gmDb)} at ${r.gmHz.toFixed(1)} Hz` : "∞ (no −180° crossing below |L| = 1)") +
      "; on the model";
    // the slowest closed-loop pole on the machine: how long the loop rings
    const tau = (rho) => (rho < 1 ? -AXIS.ts / Math.log(rho) : Infinity);
    setNum("n-pole", r.machineRho, `|z| ${r.machineRho.toFixed(5)}`);
    $("n-pole").dataset.model = String(r.modelRho);
    $("n-pole-sub").textContent = (r.machineRho < 1
      ? `on the machine: it decays with τ = ${(tau(r.machineRho) * 1e3).toPrecision(3)} ms`
      : "on the machine: on or outside the unit circle, it does not decay") + `; model ${r.modelRho.toFixed(5)}`;
    $("machine-warning").hidden = r.machineStable;
    // the table: every kind
    const rows = KINDS.map((k, i) => {
      const q = r.kinds[i];
      return `<tr class="${i === r.sel ? "sel" : ""}"><th>${k}</th><td data-value="${q.peakMotion}">${nmText(q.peakMotion)}</td>` +
        `<td data-value="${q.peakOpenLoop}">${nmText(q.peakOpenLoop)}</td>` +
        `<td data-value="${q.settling === null ? "none" : q.settling}">${msText(q.settling)}</td>` +
        `<td data-value="${q.peakForce}">${q.peakForce.toFixed(1)} N</td></tr>`;
    });
    $("kinds-body").innerHTML = rows.join("");
  }

  // What the stop or retarget did, under its fields; its numbers in full in data- attributes.
  function showSwitch(r, msOf) {
    const info = $("switch-info"), w = r.switch;
    if (!w) {
      info.textContent = `The move runs to its end: ${r.moveSamples} samples, ${msOf(r.moveSamples)} ms.`;
      for (const key of Object.keys(info.dataset)) delete info.dataset[key];
      return;
    }
    const where = `${(w.target * 1e3).toFixed(3)} mm`;
    info.textContent = (w.kind === "stop"
      ? `Stop from sample ${w.sample} (${msOf(w.sample)} ms): ${w.samples} samples, at rest at ${where} at ` +
        `${msOf(r.motionSamples)} ms;`
      : `Retarget from sample ${w.sample} (${msOf(w.sample)} ms): ${w.samples} samples to rest at ${where} at ` +
        `${msOf(r.motionSamples)} ms;`) + ` the move alone would end at ${msOf(r.moveSamples)} ms.` +
      (w.outside ? " The state was outside a bound, brought back within." : "");
    info.dataset.sample = String(w.sample);
    info.dataset.samples = String(w.samples);
    info.dataset.target = String(w.target);
    info.dataset.motion = String(r.motionSamples);
    info.dataset.start = JSON.stringify(w.start);
  }

  // ---- plots ------------------------------------------------------------------------------
  // A dashed vertical line at the switch (the new plan's first sample) on every plot.
  let switchMarker = null;   // {ms, label} or null
  const markerPlugin = {
    hooks: {
      draw: [(u) => {
        if (!switchMarker) return;
        const x = u.valToPos(switchMarker.ms, "x", true);
        if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
        const c = u.ctx, px = window.devicePixelRatio || 1;
        c.save();
        c.strokeStyle = "#b3261e";
        c.fillStyle = "#b3261e";
        c.lineWidth = 1.5 * px;
        c.setLineDash([6 * px, 4 * px]);
        c.beginPath();
        c.moveTo(x, u.bbox.top);
        c.lineTo(x, u.bbox.top + u.bbox.height);
        c.stroke();
        c.font = `${12 * px}px system-ui, sans-serif`;
        c.fillText(switchMarker.label, x + 4 * px, u.bbox.top + 14 * px);
        c.restore();
      }],
    },
  };
  function plotWidth(id) { return Math.max(280, $(id).clientWidth - 4); }
  function makePlots(r) {
    const axes = (ylabel) => [
      { label: "time from the start of the move [ms]", stroke: "#333", grid: { stroke: "#e6e6e6" }, ticks: { stroke: "#ccc" } },
      { label: ylabel, stroke: "#333", size: 64, grid: { stroke: "#e6e6e6" }, ticks: { stroke: "#ccc" } },
    ];
    const common = { height: 260, cursor: { drag: { x: true, y: false } }, legend: { live: true }, plugins: [markerPlugin] };
    const setpoint = new uPlot({
      ...common, height: 200, width: plotWidth("plot-setpoint"), title: "setpoint: the planned position, through the stop or retarget",
      scales: { x: { time: false } },
      axes: axes("position [mm]"),
      series: [
        { label: "t [ms]", value: (u, x) => (x == null ? "" : x.toFixed(2)) },
        { label: "setpoint [mm]", stroke: "#1f5fbf", width: 1.5, value: (u, y) => (y == null ? "" : y.toFixed(4)) },
        { label: "the move without the switch [mm]", stroke: "#999", width: 1, dash: [4, 3],
          value: (u, y) => (y == null ? "" : y.toFixed(4)) },
      ],
    }, setpointData(r), $("plot-setpoint"));
    const error = new uPlot({
      ...common, width: plotWidth("plot-error"), title: "servo error e = r − y, acceleration vs snap feedforward",
      scales: { x: { time: false } },
      axes: axes("servo error [nm]"),
      series: [
        { label: "t [ms]", value: (u, x) => (x == null ? "" : x.toFixed(2)) },
        { label: "acceleration [nm]", stroke: "#d9822b", width: 1.5, value: (u, y) => (y == null ? "" : y.toFixed(2)) },
        { label: "snap [nm]", stroke: "#1f5fbf", width: 1.5, value: (u, y) => (y == null ? "" : y.toFixed(2)) },
      ],
    }, [r.series.t, r.series.errAcc, r.series.errSnap], $("plot-error"));
    const force = new uPlot({
      ...common, width: plotWidth("plot-force"), title: "force on the machine, feedback + feedforward, and the feedforward alone",
      scales: { x: { time: false } },
      axes: axes("force [N]"),
      series: [
        { label: "t [ms]", value: (u, x) => (x == null ? "" : x.toFixed(2)) },
        { label: "u, feedback + feedforward [N]", stroke: "#2a7d3c", width: 1.5, value: (u, y) => (y == null ? "" : y.toFixed(3)) },
        { label: "feedforward f [N]", stroke: "#999", width: 1, dash: [4, 3], value: (u, y) => (y == null ? "" : y.toFixed(3)) },
      ],
    }, [r.series.t, r.series.control, r.series.force], $("plot-force"));
    return { setpoint, error, force };
  }
  // the move without the switch only where there is one (else it is the setpoint itself)
  function setpointData(r) {
    return [r.series.t, r.series.setpoint, r.switch ? r.series.original : new Array(r.samples).fill(null)];
  }
  function draw(r) {
    switchMarker = r.switch ? { ms: r.switch.sample * AXIS.ts * 1e3, label: r.switch.kind } : null;
    if (!plots) { plots = makePlots(r); return; }
    plots.setpoint.setData(setpointData(r));
    plots.error.setData([r.series.t, r.series.errAcc, r.series.errSnap]);
    plots.force.setData([r.series.t, r.series.control, r.series.force]);
    plots.force.series[1].label = `u (${r.v.kind}) [N]`;
    const legend = document.querySelectorAll("#plot-force .u-legend .u-series")[1];
    if (legend) legend.querySelector(".u-label").textContent = `u, ${r.v.kind} feedforward [N]`;
  }
  function resize() {
    if (!plots) return;
    plots.setpoint.setSize({ width: plotWidth("plot-setpoint"), height: 200 });
    plots.error.setSize({ width: plotWidth("plot-error"), height: 260 });
    plots.force.setSize({ width: plotWidth("plot-force"), height: 260 });
  }

  // ---- the axis file ---------------------------------------------------------------------
  function tomlNum(x) { return fmtRepr(x); }
  function tomlText() {
    const r = settingsFromForm();
    if (Object.keys(r.errors).length) return null;
    const v = r.v;
    const L = [];
    const kv = (k, x) => L.push(`${k} = ${typeof x === "string" ? JSON.stringify(x) : tomlNum(x)}`);
    const ki = (k, x) => L.push(`${k} = ${String(x)}`);   // whole numbers: TOML integers
    L.push(`# axis file from snapff page (${AXIS.name}): the page's settings. \`snapff simulate FILE\``);
    L.push("# reproduces the page's numbers (with sensor noise: its statistics, not its samples).");
    if (v.switch !== "none") {
      const t = switchSample(v.switch_ms) * AXIS.ts;   // the switch's sample, in seconds
      L.push(`# The page's ${switchName(v.switch)} ${show(v.switch_ms)} ms is not part of an axis file: this file runs the`,
        `# move to its end; \`snapff simulate FILE ${v.switch === "stop" ? `--stop ${fmtRepr(t)}` :
          `--retarget ${fmtRepr(t)}:${show(v.switch_target)}`}\` switches at the same sample.`);
    }
    kv("name", AXIS.name); kv("ts", AXIS.ts);
    L.push("", "[plant]"); kv("mass", AXIS.plant.mass);
    L.push("modes = [");
    for (const m of AXIS.plant.modes)
      L.push(`  { freq_hz = ${tomlNum(m.freq_hz)}, damping = ${tomlNum(m.damping)}, gain = ${tomlNum(m.gain)} },`);
    L.push("]");
    L.push("", "[feedback]"); kv("crossover_hz", v.crossover_hz); kv("lead_ratio", fb.lead_ratio);
    if (fb.lowpass_hz !== null) kv("lowpass_hz", fb.lowpass_hz);
    kv("lowpass_damping", fb.lowpass_damping);
    if (v.max_sensitivity_db !== null) kv("max_sensitivity_db", v.max_sensitivity_db);
    L.push("", "[setpoint]");
    kv("distance", v.distance); kv("v_max", v.v_max); kv("a_max", v.a_max); kv("j_max", v.j_max);
    if (v.d_max !== null) kv("d_max", v.d_max);
    ki("pre_samples", sp.pre_samples); ki("post_samples", sp.post_samples);
    L.push("", "[feedforward]"); kv("kind", v.kind); kv("snap_source", ff.snap_source);
    kv("mass", v.ff_mass); kv("snap_gain", v.ff_snap_gain);
    if (v.ff_viscous) kv("viscous", v.ff_viscous);
    if (v.ff_coulomb) kv("coulomb", v.ff_coulomb);
    if (v.ff_jerk_gain) kv("jerk_gain", v.ff_jerk_gain);
    if (v.ff_offset) kv("offset", v.ff_offset);
    if (ff.coulomb_velocity) kv("coulomb_velocity", ff.coulomb_velocity);
    L.push("", "[simulation]"); ki("delay", sim.delay); kv("noise_std", noiseStd(v));
    if (sim.seed !== null) ki("seed", sim.seed);
    if (sim.quantization !== null) kv("quantization", sim.quantization);
    if (sim.force_limit !== null) kv("force_limit", sim.force_limit);
    L.push("", "[machine]"); kv("mass_scale", massScale(v)); kv("freq_scale", v.freq_scale); kv("damping_scale", v.damping_scale);
    if (v.coulomb) kv("coulomb", v.coulomb);
    if (v.viscous) kv("viscous", v.viscous);
    if (mc.stribeck) { kv("stribeck", mc.stribeck); kv("stribeck_velocity", mc.stribeck_velocity); }
    return L.join("\n") + "\n";
  }
  function openToml() {
    const text = tomlText();
    if (text === null) { $("status").textContent = "fix the refused inputs first: the axis file is made from valid settings"; return; }
    $("toml-text").value = text;
    $("toml-download").href = URL.createObjectURL(new Blob([text], { type: "application/toml" }));
    $("toml-download").download = `${AXIS.name}_page.toml`;
    $("toml-panel").hidden = false;
    copyToml();
  }
  function copyToml() {
    const text = $("toml-text").value;
    const done = (ok) => { $("toml-note").textContent = ok ? "copied to the clipboard" : "select the text and copy it (the clipboard is not available here)"; };
    try {
      if (navigator.clipboard && window.isSecureContext) navigator.clipboard.writeText(text).then(() => done(true), () => done(false));
      else done(false);
    } catch (e) { done(false); }
  }

  // ---- start -------------------------------------------------------------------------------
  async function start() {
    const b64 = document.getElementById("wasm-data").textContent.trim();
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    const { instance } = await WebAssembly.instantiate(bytes, {});
    wasm = instance.exports;
    if (wasm.page_input_count() !== IN.COUNT || wasm.page_output_count() !== OUT.COUNT ||
        wasm.page_max_modes() !== MAX_MODES)
      throw new Error("page.js and snapff_page.wasm disagree on their layout: rebuild the package");
    buildForm();
    $("fixed").textContent = fixedText();
    update("load");
    if (last) {  // the switch's default time: the middle of the axis file's move, on a sample
      switchDefaults.ms = fmtRepr(Number((Math.round(last.moveSamples / 2) * AXIS.ts * 1e3).toPrecision(12)));
      $("switch_ms").value = switchDefaults.ms;
    }
    $("switch_target").value = switchDefaults.target;
    window.addEventListener("resize", resize);
    document.body.dataset.ready = "1";
  }
  function fixedText() {
    const m = AXIS.plant.modes.map((q) => `${fmtG(q.freq_hz)} Hz (ζ ${fmtG(q.damping)}, k ${fmtG(q.gain)})`).join(", ");
    return `${AXIS.name}: ts = ${fmtG(AXIS.ts * 1e3)} ms; model m = ${fmtG(AXIS.plant.mass)} kg, modes ${m || "none"}; ` +
      `PD lead ratio ${fmtG(fb.lead_ratio)}, low-pass ${fb.lowpass_hz === null ? "5 × crossover" : fmtG(fb.lowpass_hz) + " Hz"} ` +
      `(ζ ${fmtG(fb.lowpass_damping)}); rest ${sp.pre_samples} + ${sp.post_samples} samples; snap from ${ff.snap_source}; ` +
      `delay ${sim.delay} samples`;
  }

  // for tests and the benchmark: the numbers in full precision, and a timed update
  window.snapffPage = {
    result: () => (last ? {
      moveSamples: last.moveSamples, samples: last.samples, kinds: last.kinds, gain: last.gain,
      sensDb: last.sensDb, deltaModel: last.deltaModel, deltaMachine: last.deltaMachine,
      machineStable: last.machineStable, sos: Array.from(last.o.slice(OUT.SOS, OUT.SOS + 10)),
      crossoverHz: last.crossoverHz, pmDeg: last.pmDeg, pmHz: last.pmHz, gmDb: last.gmDb, gmHz: last.gmHz,
      modelRho: last.modelRho, machineRho: last.machineRho,
    } : null),
    toml: () => tomlText(),
    // the last good result's switch and signals in SI units: setpoint [m], error[kind] [m]
    signals: () => (last ? { switch: last.switch, motionSamples: last.motionSamples, pre: last.o[OUT.PRE],
      setpoint: Array.from(last.raw.setpoint), error: last.raw.error.map((e) => Array.from(e)) } : null),
    latency: () => lastLatency,
    // the design alone at a crossover (the model loop): its stage, for the stability sweep
    designStage: (fc) => {
      const { v } = settingsFromForm();
      v.crossover_hz = fc; v.max_sensitivity_db = null;
      const r = run(v);
      return {
        stage: r.stage, sensDb: r.o[OUT.SENS_DB], gain: r.o[OUT.GAIN], crossoverHz: r.o[OUT.CROSSOVER_HZ],
        pmDeg: r.o[OUT.PM_DEG], pmHz: r.o[OUT.PM_HZ], gmDb: r.o[OUT.GM_DB], gmHz: r.o[OUT.GM_HZ], modelRho: r.o[OUT.MODEL_RHO],
      };
    },
  };
  start().catch((e) => {
    $("status").textContent = `the page could not start: ${e && e.message ? e.message : e}`;
    document.body.dataset.internalError = String(e && e.message ? e.message : e);
  });
})();
