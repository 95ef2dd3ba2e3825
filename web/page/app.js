// The isusim explorer: inputs built from the key table of the WebAssembly
// module (units, ranges, docs), the studies of the command line run on every
// change (cycle, damper, static, and a sweep of the orifice diameter), plots
// drawn with uPlot. The configuration is the command line's --set list; the
// page holds no physics and no ranges of its own.
'use strict';

(function () {
  // The keys shown first (the rest are under "All keys"); their units, ranges
  // and meanings come from the key table.
  const MAIN_KEYS = [
    'damper.orifice_diameter', 'spring.pre_deflection', 'gas.static_load', 'gas.charge_pressure',
    'motion.frequency', 'damper.C1', 'damper.C2', 'damper.C3', 'damper.C4', 'gas.model', 'gas.process',
  ];
  const SWEEP_KEY = 'damper.orifice_diameter';
  const SWEEP_POINTS = 17;    // geometric, 0.5 to 2 times the current diameter, the current one in the middle
  const DAMPER_POINTS = 400;  // steps per leg, as `isusim damper`
  const STATIC_POINTS = 201;  // as `isusim static`

  // Summary numbers: element id, label, summary key (SI), display unit and its size in SI.
  const SUMMARY = [
    { id: 'energy', label: 'damping energy E_D per cycle', study: 'cycle', key: 'energy_J', unit: 'J', si: 1, primary: true },
    { id: 'crack-flow-jounce', label: 'cracking flow, jounce', study: 'cycle', key: 'crack_flow_jounce_m3_s', unit: 'L/min', si: 1e-3 / 60 },
    { id: 'crack-flow-rebound', label: 'cracking flow, rebound', study: 'cycle', key: 'crack_flow_rebound_m3_s', unit: 'L/min', si: 1e-3 / 60 },
    { id: 'force-max', label: 'largest wheel force', study: 'cycle', key: 'wheel_force_max_N', unit: 'kN', si: 1e3 },
    { id: 'force-min', label: 'smallest wheel force', study: 'cycle', key: 'wheel_force_min_N', unit: 'kN', si: 1e3 },
    { id: 'charge-pressure', label: 'charge pressure p_g0 at SP', study: 'cycle', key: 'charge_pressure_Pa', unit: 'MPa', si: 1e6 },
    { id: 'gas-pressure-max', label: 'largest gas pressure', study: 'cycle', key: 'gas_pressure_max_Pa', unit: 'MPa', si: 1e6 },
    { id: 'damper-pressure-max', label: 'largest damper pressure drop', study: 'cycle', key: 'damper_pressure_max_Pa', unit: 'MPa', si: 1e6 },
    { id: 'pressure-min', label: 'lowest oil pressure (absolute)', study: 'cycle', key: 'pressure_min_Pa', unit: 'MPa', si: 1e6 },
    { id: 'max-velocity', label: 'largest wheel velocity', study: 'cycle', key: 'max_wheel_velocity_m_s', unit: 'm/s', si: 1 },
    { id: 'static-force', label: 'static wheel force at SP', study: 'static', key: 'static_force_N', unit: 'kN', si: 1e3 },
    { id: 'stiffness', label: 'stiffness at SP', study: 'static', key: 'stiffness_at_sp_N_m', unit: 'kN/m', si: 1e3 },
    { id: 'choke-flow-jounce', label: 'choking flow, jounce', study: 'damper', key: 'choke_flow_jounce_m3_s', unit: 'L/min', si: 1e-3 / 60 },
  ];

  const $ = (sel, root = document) => root.querySelector(sel);
  const el = (tag, props = {}, children = []) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(props)) {
      if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('data-') || k === 'for') e.setAttribute(k, v);
      else e[k] = v;
    }
    for (const c of children) e.append(c);
    return e;
  };
  const BARE_NUMBER = /^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$/;
  const shown = (x, digits = 12) => (Number.isFinite(x) ? String(Number(x.toPrecision(digits))) : String(x));

  let mod = null;            // the WebAssembly module
  let specs = new Map();     // key -> key table entry
  const overrides = new Map();  // key -> value as given (with unit), in the order given
  let good = null;           // the last assignments that resolved
  let plots = {};
  const inputs = new Map();  // key -> its input or select
  let applies = {};          // key -> whether it applies (keys with a condition, KeySpec::applies_when)
  let generation = 0;        // evaluations started (a pending sweep of an older one is dropped)
  let inputTime = null;      // when the first input of the pending evaluation came
  let pending = false;

  const assignmentsOf = (map) => [...map].map(([k, v]) => `${k}=${v}`);

  // --- inputs ---------------------------------------------------------------

  function rangeText(s) {
    if (s.dimension === 'choice') return 'one of ' + s.choices.join(', ');
    if (s.dimension === 'text') return 'a file path';
    const bound = (x, inf) => (x === null ? inf : shown(x / s.display_factor));
    const lo = (s.min_inclusive ? '[' : '(') + bound(s.min, '−∞');
    const hi = bound(s.max, '∞') + (s.max_inclusive ? ']' : ')');
    const unit = s.display_unit ? ' ' + s.display_unit : '';
    return (s.dimension === 'count' ? 'whole number in ' : '') + `${lo}, ${hi}${unit}`;
  }

  // The text a field shows for a value given with a unit ("4 mm" -> "4").
  const fieldTexts = new Map();
  function fieldText(s, value) {
    if (s.dimension === 'choice' || s.dimension === 'text') return value;
    const memo = s.key + '=' + value;
    if (!fieldTexts.has(memo)) {
      const r = mod.parseValue(s.key, value);
      fieldTexts.set(memo, r.ok ? shown(r.value / s.display_factor) : value);
    }
    return fieldTexts.get(memo);
  }

  // The value a field's text stands for: a bare number is in the display unit.
  function valueOf(s, text) {
    const t = text.trim();
    if (s.dimension !== 'choice' && s.dimension !== 'text' && s.display_unit && BARE_NUMBER.test(t)) {
      return `${t} ${s.display_unit}`;
    }
    return t;
  }

  function makeField(s) {
    const id = 'in-' + s.key.replace(/[^\w]/g, '-');
    let input;
    if (s.dimension === 'choice') {
      input = el('select', { id, 'data-key': s.key }, s.choices.map((c) => el('option', { value: c, text: c })));
      input.addEventListener('change', () => onInput(s, input.value));
    } else {
      input = el('input', { id, type: 'text', 'data-key': s.key, inputMode: 'decimal', spellcheck: false,
        autocomplete: 'off' });
      input.addEventListener('input', () => onInput(s, input.value));
    }
    input.title = s.doc;
    inputs.set(s.key, input);
    const label = el('label', { for: id }, [el('span', { text: s.doc }), el('br'), el('span', { class: 'key', text: s.key })]);
    const extra = [];
    if (s.exclusive_with) extra.push(` · or ${s.exclusive_with}`);
    const range = el('span', { class: 'range', text: rangeText(s) + extra.join('') });
    if (s.range_reason) range.title = s.range_reason;
    return el('div', { class: 'field', 'data-field': s.key }, [
      label,
      el('div', { class: 'row' }, [input, el('span', { class: 'unit', text: s.display_unit || '' }), range]),
      el('div', { class: 'applies', text: s.applies_text ? 'applies only with ' + s.applies_text : '' }),
      el('div', { class: 'msg', 'data-error-for': s.key }),
    ]);
  }

  function buildInputs() {
    const main = $('#main-inputs');
    for (const k of MAIN_KEYS) if (specs.has(k)) main.append(makeField(specs.get(k)));
    const other = $('#other-inputs');
    let section = '';
    for (const s of specs.values()) {
      if (MAIN_KEYS.includes(s.key)) continue;
      const sec = s.key.split('.')[0];
      if (sec !== section) {
        other.append(el('div', { class: 'section-title', text: sec }));
        section = sec;
      }
      other.append(makeField(s));
    }
  }

  // Shows the state in every field except the one being typed in.
  function refreshFields(summaries = null) {
    for (const s of specs.values()) {
      const input = inputs.get(s.key);
      if (!input || input === document.activeElement) continue;
      const partnerGiven = s.exclusive_with && overrides.has(s.exclusive_with);
      let text = '';
      if (overrides.has(s.key)) text = fieldText(s, overrides.get(s.key));
      else if (!partnerGiven && s.default) text = fieldText(s, s.default);
      if (s.dimension === 'choice') input.value = text || s.choices[0];
      else input.value = text;
      input.placeholder = placeholderOf(s, partnerGiven, summaries);
    }
    for (const [key, input] of inputs) {
      const off = applies[key] === false;
      input.disabled = off;
      input.closest('.field').classList.toggle('inapplicable', off);
    }
  }

  // The overrides that apply under the choices they make (a key whose
  // condition does not hold is kept in its field, greyed, but not used):
  // the applicability follows the kept keys until it settles.
  function applicableOverrides() {
    let used = new Map(overrides);
    for (let pass = 0; pass < 8; ++pass) {
      const r = mod.applicable(assignmentsOf(used));
      if (!r.ok) break;  // a bad value: the evaluation reports it
      applies = r.keys;
      const next = new Map([...overrides].filter(([k]) => applies[k] !== false));
      const same = next.size === used.size && [...next.keys()].every((k) => used.has(k));
      used = next;
      if (same) break;
    }
    return used;
  }

  // What an empty field stands for: a derived or solved value.
  function placeholderOf(s, partnerGiven, summaries) {
    const c = summaries && summaries.cycle;
    const solved = { 'gas.charge_pressure': c && c.charge_pressure_Pa, 'motion.max_velocity': c && c.max_wheel_velocity_m_s };
    if (solved[s.key] !== undefined && solved[s.key] !== null) return 'solved: ' + shown(solved[s.key] / s.display_factor, 5);
    if (s.derived) return 'derived';
    if (partnerGiven || s.exclusive_with) return `not set (${s.exclusive_with})`;
    return '';
  }

  function onInput(s, text) {
    const value = valueOf(s, text);
    if (value === '') overrides.delete(s.key);  // an empty field: the built-in value
    else {
      overrides.delete(s.key);                   // keep the order of the latest change
      overrides.set(s.key, value);
      if (s.exclusive_with) overrides.delete(s.exclusive_with);
    }
    schedule();
  }

  // One evaluation per burst of input events.
  function schedule() {
    if (inputTime === null) inputTime = performance.now();
    if (pending) return;
    pending = true;
    setTimeout(() => {
      pending = false;
      const t0 = inputTime;
      inputTime = null;
      evaluate(t0);
    }, 0);
  }

  // --- errors ---------------------------------------------------------------

  // The keys a message names, the first one first.
  function keysNamed(message) {
    const found = [];
    for (const k of specs.keys()) {
      const re = new RegExp('(^|[^\\w.])' + k.replace(/\./g, '\\.') + '(?![\\w])');
      const m = re.exec(message);
      if (m) found.push([m.index, k]);
    }
    return found.sort((a, b) => a[0] - b[0]).map(([, k]) => k);
  }

  function clearErrors() {
    for (const m of document.querySelectorAll('[data-error-for]')) m.textContent = '';
    for (const i of document.querySelectorAll('.invalid')) i.classList.remove('invalid');
    $('#general-error').hidden = true;
    $('#general-error').textContent = '';
    $('#results').classList.remove('stale');
  }

  // The message beside the input it names (a message that starts with a key
  // belongs to that key; a cross-check to every key it names), else on top.
  function showError(r) {
    clearErrors();
    const named = keysNamed(r.error);
    const own = named.length && r.error.startsWith(named[0]) ? [named[0]] : named;
    let placed = false;
    for (const k of own) {
      const slot = document.querySelector(`[data-error-for="${k}"]`);
      if (!slot) continue;
      slot.textContent = r.error;
      inputs.get(k).classList.add('invalid');
      if (!MAIN_KEYS.includes(k)) $('#all-keys').open = true;
      placed = true;
    }
    if (!placed || r.kind !== 'input') {
      $('#general-error').textContent = (r.kind === 'input' ? '' : `${r.kind} error: `) + r.error;
      $('#general-error').hidden = false;
    }
    $('#results').classList.add('stale');
    $('#status').textContent = 'not valid: the results of the last valid configuration are shown';
    document.body.dataset.state = 'invalid';
  }

  // --- results --------------------------------------------------------------

  function showSummary(summaries) {
    for (const item of SUMMARY) {
      const e = document.getElementById(item.id);
      const v = summaries[item.study][item.key];
      e.dataset.value = String(v);
      $('.value', e).textContent = shown(v / item.si, 4);
    }
    const c = summaries.cycle;
    const valve = document.getElementById('valve');
    valve.dataset.value = c.choked ? 'choked' : c.cracked ? 'cracked' : 'closed';
    $('.value', valve).textContent = c.choked ? 'cracks and chokes' : c.cracked ? 'cracks' : 'stays closed';
  }

  function buildSummary() {
    const box = $('#summary');
    for (const item of SUMMARY) {
      box.append(el('div', { id: item.id, class: 'item' + (item.primary ? ' primary' : ''), title: item.key }, [
        el('span', { class: 'label', text: item.label }), el('span', { class: 'value', text: '–' }), ' ',
        el('span', { class: 'unit', text: item.unit }),
      ]));
    }
    box.append(el('div', { id: 'valve', class: 'item', title: 'cracked, choked' }, [
      el('span', { class: 'label', text: 'damper valve' }), el('span', { class: 'value', text: '–' }),
    ]));
  }

  // Cavitation is outside the model's validity: said, and marked on the orbit.
  function showCavitation(cycle) {
    const c = cycle.summary;
    const box = $('#cavitation');
    box.dataset.value = String(Boolean(c.cavitation));
    box.hidden = !c.cavitation;
    cavitationMarker = null;
    if (!c.cavitation) return;
    const o = c.cavitation_onset;
    box.textContent = `Cavitation: the oil pressure falls to ${shown(c.pressure_min_Pa / 1e6, 4)} MPa, below the vapour ` +
      `pressure ${shown(c.vapour_pressure_Pa / 1e3, 4)} kPa, from t = ${shown(o.time_s, 4)} s (wheel at ` +
      `${shown(o.wheel_displacement_m * 1e3, 4)} mm) for ${shown(o.duration_s, 4)} s. The model does not hold there ` +
      '(the oil column would break); the numbers of that part of the period are not physical.';
    const t = cycle.tables.cycle;
    let best = 0;
    for (let i = 1; i < t.t_s.length; ++i) if (Math.abs(t.t_s[i] - o.time_s) < Math.abs(t.t_s[best] - o.time_s)) best = i;
    cavitationMarker = { x: t.W_D_m[best] * 1e3, y: t.F_w_N[best] / 1e3, label: 'cavitation', color: '#e67e22' };
  }

  function showEvents(events) {
    const body = $('#events tbody');
    body.replaceChildren();
    const n = events.type.length;
    for (let i = 0; i < n; ++i) {
      body.append(el('tr', {}, [
        el('td', { text: events.type[i] }), el('td', { text: events.direction[i] }),
        el('td', { text: shown(events.time_s[i], 4) }), el('td', { text: shown(events.wheel_displacement_m[i] * 1e3, 4) }),
        el('td', { text: shown(events.flow_m3_s[i] * 6e4, 4) }), el('td', { text: shown(events.wheel_force_N[i] / 1e3, 4) }),
      ]));
    }
  }

  // --- plots ----------------------------------------------------------------

  // A line through the points in their order (the orbit and the p-Q loop are
  // not functions of x).
  function polyline(u, si) {
    const [xs, ys] = u.data[si];
    const path = new Path2D();
    let pen = false;
    for (let i = 0; i < xs.length; ++i) {
      const x = xs[i];
      const y = ys[i];
      if (x === null || y === null || !Number.isFinite(x) || !Number.isFinite(y)) {
        pen = false;
        continue;
      }
      const px = u.valToPos(x, 'x', true);
      const py = u.valToPos(y, 'y', true);
      if (pen) path.lineTo(px, py);
      else path.moveTo(px, py);
      pen = true;
    }
    return { stroke: path, fill: null, clip: null, band: null, gaps: null, flags: 0 };
  }

  // Labelled markers drawn over a plot: [{x, y, label, color}].
  function markerHook(getMarkers) {
    return (u) => {
      const ctx = u.ctx;
      const r = uPlot.pxRatio;
      ctx.save();
      ctx.beginPath();
      ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
      ctx.clip();
      ctx.font = `${11 * r}px system-ui, sans-serif`;
      for (const m of getMarkers()) {
        const px = u.valToPos(m.x, 'x', true);
        const py = u.valToPos(m.y, 'y', true);
        ctx.fillStyle = m.color;
        ctx.beginPath();
        ctx.arc(px, py, 4 * r, 0, 2 * Math.PI);
        ctx.fill();
        if (m.label) ctx.fillText(m.label, px + 6 * r, py - 5 * r);
      }
      ctx.restore();
    };
  }

  function makePlot(target, { x, y, series, markers }) {
    const width = Math.max(300, target.clientWidth);
    const opts = {
      mode: 2,
      width,
      height: target.dataset.height ? Number(target.dataset.height) : 300,
      legend: { live: false },
      cursor: { drag: { x: true, y: true, uni: 20 }, points: { show: false } },
      scales: { x: { time: false, auto: true }, y: { auto: true } },
      axes: [{ label: x, size: 40 }, { label: y, size: 60 }],
      series: [{}, ...series.map((s) => ({
        label: s.label, stroke: s.color, width: s.width || 1.5, paths: polyline, points: { show: false },
        facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }],
      }))],
      hooks: markers ? { draw: [markerHook(markers)] } : {},
    };
    const empty = [null, ...series.map(() => [[], []])];
    return new uPlot(opts, empty, target);
  }

  const EVENT_COLORS = { crack: '#c0392b', reseat: '#16a085', choke: '#8e44ad', unchoke: '#d68910' };
  let orbitMarkers = [];
  let cavitationMarker = null;
  let sweepMarkers = [];

  function buildPlots() {
    $('#plot-orbit').dataset.height = '360';
    plots.orbit = makePlot($('#plot-orbit'), {
      x: 'wheel travel W_D [mm]', y: 'wheel force F_w [kN]',
      series: [{ label: 'undamped spring curve', color: '#7f8c8d', width: 1.2 }, { label: 'orbit (damped)', color: '#1f5fa8', width: 2 }],
      markers: () => (cavitationMarker ? [...orbitMarkers, cavitationMarker] : orbitMarkers),
    });
    plots.pq = makePlot($('#plot-pq'), {
      x: 'flow Q [L/min]', y: 'pressure drop Δp [MPa]', series: [{ label: 'valve characteristic', color: '#1f5fa8' }],
    });
    plots.sweep = makePlot($('#plot-sweep'), {
      x: 'orifice diameter d1 [mm]', y: 'damping energy E_D [kJ]', series: [{ label: 'E_D per cycle', color: '#1f5fa8' }],
      markers: () => sweepMarkers,
    });
    window.addEventListener('resize', () => {
      for (const [name, p] of Object.entries(plots)) {
        const target = $('#plot-' + name);
        p.setSize({ width: Math.max(300, target.clientWidth), height: p.height });
      }
    });
  }

  function scaled(xs, f) {
    const out = new Float64Array(xs.length);
    for (let i = 0; i < xs.length; ++i) out[i] = xs[i] * f;
    return out;
  }

  function drawResults(cycle, damper) {
    const t = cycle.tables.cycle;
    const W = scaled(t.W_D_m, 1e3);
    orbitMarkers = [];
    const ev = cycle.tables.events;
    for (let i = 0; i < ev.type.length; ++i) {
      orbitMarkers.push({ x: ev.wheel_displacement_m[i] * 1e3, y: ev.wheel_force_N[i] / 1e3,
        label: `${ev.type[i]} ${ev.direction[i]}`, color: EVENT_COLORS[ev.type[i]] || '#000' });
    }
    plots.orbit.setData([null, [W, scaled(t.F_w_undamped_N, 1e-3)], [W, scaled(t.F_w_N, 1e-3)]]);
    const d = damper.tables.damper;
    plots.pq.setData([null, [scaled(d.flow_m3_s, 6e4), scaled(d.pressure_drop_Pa, 1e-6)]]);
  }

  // E_D against d1 around the current d1 (`isusim sweep --vary`), after the
  // other plots are drawn.
  function runSweep(assignments, gen) {
    const spec = specs.get(SWEEP_KEY);
    const given = assignments.find((a) => a.startsWith(SWEEP_KEY + '='));
    const r = mod.parseValue(SWEEP_KEY, given ? given.slice(SWEEP_KEY.length + 1) : spec.default);
    if (!r.ok) return;
    const d1 = r.value;
    const values = [];
    for (let i = 0; i < SWEEP_POINTS; ++i) {
      const v = i === (SWEEP_POINTS - 1) / 2 ? d1 : d1 * Math.pow(2, (i - (SWEEP_POINTS - 1) / 2) / ((SWEEP_POINTS - 1) / 2));
      const inLo = spec.min === null || (spec.min_inclusive ? v >= spec.min : v > spec.min);
      const inHi = spec.max === null || (spec.max_inclusive ? v <= spec.max : v < spec.max);
      if (inLo && inHi) values.push(v);
    }
    const t0 = performance.now();
    const s = mod.sweep(assignments, `${SWEEP_KEY}=${values.join(',')}`);
    if (gen !== generation) return;
    if (!s.ok) {
      $('#plot-sweep').dataset.error = s.error;
      return;
    }
    const t = s.tables.sweep;
    const xs = [];
    const ys = [];
    const dcol = Object.keys(t).find((c) => c.startsWith(SWEEP_KEY));
    for (let i = 0; i < t.status.length; ++i) {
      if (t.status[i] !== 'ok') continue;
      xs.push(t[dcol][i] * 1e3);
      ys.push(t.energy_J[i] / 1e3);
    }
    const mid = values.indexOf(d1);
    const cur = mid >= 0 && t.status[mid] === 'ok' ? t.energy_J[mid] : null;
    sweepMarkers = cur === null ? [] : [{ x: d1 * 1e3, y: cur / 1e3, label: 'current', color: '#c0392b' }];
    plots.sweep.setData([null, [xs, ys]]);
    const target = $('#plot-sweep');
    target.dataset.d1 = JSON.stringify(xs.map((x) => x / 1e3));
    target.dataset.energy = JSON.stringify(ys.map((y) => y * 1e3));
    target.dataset.current = cur === null ? '' : String(cur);
    const ms = performance.now() - t0;
    document.body.dataset.sweepMs = ms.toFixed(1);
    document.body.dataset.sweeps = String(Number(document.body.dataset.sweeps || 0) + 1);
    $('#status').textContent += ` · sweep of ${values.length} cycles ${ms.toFixed(0)} ms`;
  }

  // --- evaluation -----------------------------------------------------------

  function queryOf(map) {
    return [...map].map(([k, v]) => `${encodeURIComponent(k)}=${encodeURIComponent(v)}`).join('&');
  }

  // The address follows the valid state, at most every 200 ms (the browser
  // limits and a history update costs milliseconds).
  let stateTimer = null;
  function showState(map) {
    const url = location.pathname + (map.size ? '?' + queryOf(map) : '');
    clearTimeout(stateTimer);
    stateTimer = setTimeout(() => {
      try {
        history.replaceState(null, '', url);
      } catch (e) { /* a host that forbids it: the state stays in the page */ }
      document.body.dataset.address = url;
    }, 200);
  }

  function evaluate(t0 = performance.now()) {
    const gen = ++generation;
    const used = applicableOverrides();
    const assignments = assignmentsOf(used);
    const tc = performance.now();
    const cycle = mod.cycle(assignments);
    if (!cycle.ok) return showError(cycle);
    const damper = mod.damper(assignments, DAMPER_POINTS);
    if (!damper.ok) return showError(damper);
    const stat = mod.staticCurve(assignments, STATIC_POINTS);
    if (!stat.ok) return showError(stat);
    const tp = performance.now();
    clearErrors();
    good = assignments;
    const summaries = { cycle: cycle.summary, damper: damper.summary, static: stat.summary };
    showSummary(summaries);
    showEvents(cycle.tables.events);
    drawResults(cycle, damper);
    refreshFields(summaries);
    showState(used);
    $('#results').dataset.assignments = JSON.stringify(assignments);
    $('#download-toml').disabled = false;
    $('#reset').disabled = overrides.size === 0;
    showCavitation(cycle);
    // uPlot draws in a microtask: measure after it.
    Promise.resolve().then(() => {
      const tEnd = performance.now();
      const ms = tEnd - t0;
      document.body.dataset.redrawMs = ms.toFixed(1);
      document.body.dataset.computeMs = (tp - tc).toFixed(1);
      document.body.dataset.redraws = String(Number(document.body.dataset.redraws || 0) + 1);
      document.body.dataset.state = 'valid';
      $('#status').textContent = `${cycle.summary.samples_per_cycle} samples per period · model ${(tp - tc).toFixed(0)} ms` +
        ` · redraw ${ms.toFixed(0)} ms`;
      // The sweep (17 cycles) after the frame that shows the rest.
      requestAnimationFrame(() => setTimeout(() => runSweep(assignments, gen), 0));
    });
  }

  function downloadToml() {
    const r = mod.configToml(good || []);
    if (!r.ok) return showError(r);
    const a = el('a', { href: URL.createObjectURL(new Blob([r.toml], { type: 'application/toml' })), download: 'isusim.toml' });
    document.body.append(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  // The state of the address: ?damper.orifice_diameter=5%20mm&motion.frequency=0.5%20Hz
  function readQuery() {
    const unknown = [];
    for (const [k, v] of new URLSearchParams(location.search)) {
      const s = specs.get(k);
      if (!s) {
        const r = mod.configToml([`${k}=${v}`]);  // the command line's message for an unknown key
        unknown.push(r.ok ? `unknown key ${k}` : r.error);
        continue;
      }
      overrides.delete(k);
      overrides.set(k, v);
      if (s.exclusive_with) overrides.delete(s.exclusive_with);
    }
    return unknown;
  }

  async function start() {
    mod = await createIsusim();
    specs = new Map(mod.keyTable().map((s) => [s.key, s]));
    buildInputs();
    buildSummary();
    buildPlots();
    const unknown = readQuery();
    refreshFields();
    $('#download-toml').addEventListener('click', downloadToml);
    $('#reset').addEventListener('click', () => {
      overrides.clear();
      refreshFields();
      schedule();
    });
    evaluate();
    if (unknown.length) {
      $('#general-error').textContent = unknown.join('\n') + '\n(ignored: not a key of the configuration)';
      $('#general-error').hidden = false;
    }
    document.body.dataset.ready = 'true';
  }

  start().catch((e) => {
    $('#status').textContent = 'the model failed to load: ' + e;
    document.body.dataset.ready = 'failed';
    throw e;
  });
})();
