/* hydrosleigh explore: the phase plane of the sleigh, computed in the page.
 * The data block (id "hs-data") holds the library's results for the start parameters; every
 * formula below is the library's own (src/hydrosleigh/model, dynamics/reduced.py,
 * analysis/energies.py, regions.py, plotting/phase.py), replicated for the sliders. */
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("hs-data").textContent);
  const EPS = 2.220446049250313e-16;
  const CRITICAL_RTOL = 16 * EPS, ON_LINE_RTOL = 16 * EPS;
  const LABELS = ["I", "II", "III", "IV", "V", "VI", "VII"];
  const COLOURS = DATA.colours;
  const TRACE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"];
  const RTOL = 1e-12, ATOL = 1e-14, SAMPLES = 1001, MAX_STEPS = 400000;
  const num = (x) => (x === null ? Infinity : x);

  // ---- the model: tensor, circulation constants (model/sleigh.py, se2.py, model/inertia.py)
  function frameInverse(d, angle) {
    // Ad^-1 for Ad = [[1, 0], [R^T J d, R^T]]: [[1, 0], [-J d, R]]
    const c = Math.cos(angle), s = Math.sin(angle);
    return [[1, 0, 0], [d[1], c, -s], [-d[0], s, c]];
  }
  function changeOfFrame(t, d, angle) {
    const A = frameInverse(d, angle), out = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (let i = 0; i < 3; i++)
      for (let j = 0; j < 3; j++) {
        let v = 0;
        for (let k = 0; k < 3; k++) for (let l = 0; l < 3; l++) v += A[k][i] * t[k][l] * A[l][j];
        out[i][j] = v;
      }
    for (let i = 0; i < 3; i++) for (let j = 0; j < i; j++) out[i][j] = out[j][i] = 0.5 * (out[i][j] + out[j][i]);
    return out;
  }
  function sleighFromParams(p) {
    const b = DATA.body;
    if (!b) return Object.assign({}, DATA.sleigh);
    const [a0, b0] = b.com, m = b.mass;
    const own = [[b.inertia + m * (a0 * a0 + b0 * b0), -m * b0, m * a0], [-m * b0, m, 0], [m * a0, 0, m]];
    const d = [p.r, p.s], own2 = changeOfFrame(own, d, p.angle), fl = changeOfFrame(b.added, d, p.angle);
    const t = own2.map((row, i) => row.map((v, j) => v + b.rho * fl[i][j]));
    const sh0 = -p.kappa * b.centre[0] + p.kappa * p.r, sh1 = -p.kappa * b.centre[1] + p.kappa * p.s;
    const c = Math.cos(p.angle), s = Math.sin(p.angle);
    const alpha = c * sh0 + s * sh1, beta = -s * sh0 + c * sh1;
    return derived({ J: t[0][0], M: t[1][1], L1: t[0][2], L2: -t[0][1], Z: t[1][2], N: t[2][2],
                     rho: b.rho, alpha: alpha, beta: beta, kappa: p.kappa });
  }
  function ratio(n, d) { return d === 0 ? (n > 0 ? Infinity : 0) : n / d; }
  function derived(s) {
    s.a = s.rho * s.alpha;
    s.D = s.J * s.M - s.L2 * s.L2;
    s.E = s.J * (s.Z * s.Z) + 2 * s.Z * s.L1 * s.L2 + s.M * (s.L1 * s.L1);
    s.h0 = ratio(0.5 * s.a * s.a * s.D, s.E);
    s.h1 = ratio(0.5 * s.a * s.a * s.M, s.Z * s.Z);
    s.h2 = ratio(0.5 * s.a * s.a * s.J, s.L1 * s.L1);
    return s;
  }
  const energy = (S, om, v) => 0.5 * (S.J * om * om + S.M * v * v - 2 * S.L2 * om * v);
  const sfun = (S, om, v) => S.L1 * om + S.Z * v + S.a;

  function levelFrame(S, h) {  // analysis/level.py
    const r = Math.sqrt(2 * h), sd = Math.sqrt(S.D);
    let u, w;
    if (S.E > 0) {
      const m = Math.sqrt(S.E / S.D);
      u = [(S.M * S.L1 + S.L2 * S.Z) / (S.D * m), (S.L2 * S.L1 + S.J * S.Z) / (S.D * m)];
      w = [-S.Z / (sd * m), S.L1 / (sd * m)];
    } else {
      u = [1 / Math.sqrt(S.J), 0];
      w = [S.L2 / Math.sqrt(S.J * S.D), S.J / Math.sqrt(S.J * S.D)];
    }
    return { r: r, u: u, w: w, c: r * Math.sqrt(S.E / S.D), sd: sd,
             point: (cs, sn) => [r * (cs * u[0] + sn * w[0]), r * (cs * u[1] + sn * w[1])] };
  }
  function criticalLevels(S) {  // plotting/phase.py _critical_levels
    return [["h0", S.h0], ["h1", S.h1], ["h2", S.h2]]
      .filter((x) => isFinite(x[1]) && x[1] > 0).sort((x, y) => x[1] - y[1]);
  }
  function phaseLevels(S) {  // plotting/phase.py phase_levels
    const crit = criticalLevels(S);
    if (!crit.length) return [[null, 0.25], [null, 0.5], [null, 1.0]];
    const out = [];
    if (crit[0][0] === "h0") out.push([null, 0.35 * crit[0][1]], [null, 0.7 * crit[0][1]]);
    crit.forEach((c, i) => {
      out.push(c);
      const upper = i + 1 < crit.length ? crit[i + 1][1] : 1.6 * c[1];
      if (upper > c[1] * (1 + 1e-9)) out.push([null, 0.5 * (c[1] + upper)]);
    });
    return out;
  }
  function levelEquilibria(S, h) {  // analysis/energies.py equilibria (in floating point)
    if (S.E === 0 || !(h >= S.h0)) return [];
    const f = levelFrame(S, h);
    if (Math.abs(h - S.h0) <= CRITICAL_RTOL * S.h0) {
      const cs = S.a !== 0 ? -Math.sign(S.a) : 0;
      const p = f.point(cs, 0);
      return [{ omega: p[0], v1: p[1], stable: null }];
    }
    const root = Math.sqrt(Math.max(2 * h * S.E / S.D - S.a * S.a, 0));
    const cs = -S.a / f.c, sn = Math.min(root / f.c, 1);
    const p = f.point(cs, sn), q = f.point(cs, -sn);
    return [{ omega: p[0], v1: p[1], stable: true }, { omega: q[0], v1: q[1], stable: false }];
  }
  function bandLabel(S, h, far) {
    const lo = Math.min(S.h1, S.h2), hi = Math.max(S.h1, S.h2);
    return 2 + 2 * ((h >= lo ? 1 : 0) + (h >= hi ? 1 : 0)) + (far ? 1 : 0);
  }
  function regionLabel(S, om, v) {  // analysis/regions.py region_labels, one state
    const h = energy(S, om, v), s = sfun(S, om, v);
    if (S.E === 0) return S.a === 0 ? 0 : 1;
    if (h === 0) return S.a === 0 ? 0 : 1;
    const onLine = Math.abs(s) <= ON_LINE_RTOL * (Math.abs(S.L1 * om) + Math.abs(S.Z * v) + Math.abs(S.a));
    let near = false;
    for (const l of [S.h0, S.h1, S.h2])
      if (isFinite(l) && Math.abs(h - l) <= CRITICAL_RTOL * Math.max(l, 1e-300)) near = true;
    if (near || onLine) return 0;
    const origin = S.a !== 0 ? Math.sign(S.a) : -1;
    return h < S.h0 ? 1 : bandLabel(S, h, Math.sign(s) !== origin);
  }
  function phaseWindow(S) {
    const top = Math.max(...phaseLevels(S).map((l) => l[1]));
    return [1.15 * Math.sqrt(2 * top * S.M / S.D), 1.15 * Math.sqrt(2 * top * S.J / S.D)];
  }
  function lineOfEquilibria(S, win) {  // plotting/phase.py _line_of_equilibria
    const n = [S.L1, S.Z];
    if (n[0] === 0 && n[1] === 0) return null;
    const nn = n[0] * n[0] + n[1] * n[1], p0 = [-S.a * n[0] / nn, -S.a * n[1] / nn];
    const len = Math.hypot(n[0], n[1]), d = [-n[1] / len, n[0] / len];
    let lo = -Infinity, hi = Infinity;
    for (let k = 0; k < 2; k++) {
      if (d[k] === 0) { if (Math.abs(p0[k]) > win[k]) return null; continue; }
      const a = (-win[k] - p0[k]) / d[k], b = (win[k] - p0[k]) / d[k];
      lo = Math.max(lo, Math.min(a, b)); hi = Math.min(hi, Math.max(a, b));
    }
    if (lo >= hi) return null;
    return [[p0[0] + lo * d[0], p0[0] + hi * d[0]], [p0[1] + lo * d[1], p0[1] + hi * d[1]]];
  }
  function levelCurve(S, h, n) {
    const f = levelFrame(S, h), om = [], v = [];
    for (let i = 0; i < n; i++) {
      const psi = -Math.PI + 2 * Math.PI * i / (n - 1), p = f.point(Math.cos(psi), Math.sin(psi));
      om.push(p[0]); v.push(p[1]);
    }
    return [om, v];
  }
  function linspace(a, b, n) {  // numpy's: i * step + a, the last point b
    const o = [], step = (b - a) / (n - 1);
    for (let i = 0; i < n; i++) o.push(i === n - 1 && n > 1 ? b : i * step + a);
    return o;
  }
  function computeModel(S) {  // the layers the library draws (plotting/phase.py), in the page
    const win = phaseWindow(S), n = DATA.library.regions.n;
    const om = linspace(-win[0], win[0], n), vv = linspace(-win[1], win[1], n);
    const labels = new Int8Array(n * n);
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) labels[i * n + j] = regionLabel(S, om[j], vv[i]);
    const levels = phaseLevels(S).map((l) => {
      const c = levelCurve(S, l[1], 361);
      return { name: l[0], h: l[1], omega: c[0], v1: c[1] };
    });
    const eqs = [];
    for (const l of levels) if (l.h > 0) eqs.push(...levelEquilibria(S, l.h));
    return { source: "page", sleigh: S, window: win, levels: levels, ell: lineOfEquilibria(S, win),
             equilibria: eqs, regions: { n: n, labels: labels } };
  }
  function libraryModel() {
    const L = DATA.library, raw = atob(L.regions.labels), labels = new Int8Array(raw.length);
    for (let i = 0; i < raw.length; i++) labels[i] = raw.charCodeAt(i);
    return { source: "library", sleigh: derived(Object.assign({}, DATA.sleigh)), window: L.window,
             levels: L.levels.map((l) => ({ name: l.name, h: l.h, omega: l.omega, v1: l.v1 })),
             ell: L.ell, equilibria: L.equilibria, regions: { n: L.regions.n, labels: labels } };
  }
  function regionsNote(model) {
    const present = new Set(model.regions.labels);
    present.delete(0);
    const S = model.sleigh;
    if (!present.size)
      return "No regions: every state of this sleigh is a relative equilibrium (alpha = Z = L1 = 0), so the region layer is empty.";
    const names = [...present].sort().map((k) => LABELS[k - 1]);
    if (names.length === 7) return "";
    let why = "";
    if (S.E === 0) why = " (Z = L1 = 0: no line of equilibria, h0 = ∞)";
    else if (S.a === 0) why = " (alpha = 0: h0 = h1 = h2 = 0)";
    return "This sleigh has only region" + (names.length > 1 ? "s " : " ") + names.join(", ") + why + ".";
  }

  // ---- the motion: Dormand-Prince 5(4) with its dense output (Hairer's DOPRI5) -----------
  function rhs(S, y, out) {  // dynamics/reduced.py reduced_rhs
    const s = (S.L1 * y[0] + S.Z * y[1] + S.a) / (S.J * S.M - S.L2 * S.L2);
    out[0] = s * (S.L2 * y[0] - S.M * y[1]); out[1] = s * (S.J * y[0] - S.L2 * y[1]); out[2] = y[0];
    out[3] = y[1] * Math.cos(y[2]); out[4] = y[1] * Math.sin(y[2]);
    return out;
  }
  const A = [[], [1 / 5], [3 / 40, 9 / 40], [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]];
  const EC = [71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40];
  const DC = [-12715105075 / 11282082432, 0, 87487479700 / 32700410799, -10690763975 / 1880347072,
    701980252875 / 199316789632, -1453857185 / 822651844, 69997945 / 29380423];
  /* Integrate from y0 over [0, T] (T < 0: backward) until stop(t, y) or |t| = |T|; returns the
   * dense output's segments (Hairer's coefficients of each step) and the end time. */
  function integrate(S, y0, T, stop) {
    const dir = T < 0 ? -1 : 1, span = Math.abs(T), segs = [];
    const K = Array.from({ length: 7 }, () => new Float64Array(5)), yi = new Float64Array(5);
    let y = Float64Array.from(y0), t = 0, steps = 0, rejected = 0;
    rhs(S, y, K[0]);
    const sc0 = Math.max(...y.map(Math.abs), 1e-300), d1 = Math.max(...K[0].map(Math.abs), 1e-300);
    let h = Math.min(span, 0.01 * sc0 / d1, 0.01 * span) || span;
    while (t < span) {
      if (steps + rejected > MAX_STEPS) return { segs: segs, t: dir * t, truncated: true, steps: steps };
      if (t + h > span) h = span - t;
      const hd = dir * h;
      for (let i = 1; i < 7; i++) {
        for (let c = 0; c < 5; c++) { let acc = y[c]; for (let j = 0; j < i; j++) acc += hd * A[i][j] * K[j][c]; yi[c] = acc; }
        rhs(S, yi, K[i]);
      }
      let err = 0;
      for (let c = 0; c < 5; c++) {
        let e = 0; for (let j = 0; j < 7; j++) e += EC[j] * K[j][c];
        const sc = ATOL + RTOL * Math.max(Math.abs(y[c]), Math.abs(yi[c]));
        err += (h * e / sc) ** 2;
      }
      err = Math.sqrt(err / 5);
      if (!isFinite(err)) { h *= 0.2; rejected++; continue; }
      if (err <= 1) {
        const r = [];
        for (let c = 0; c < 5; c++) {
          const r2 = yi[c] - y[c], r3 = hd * K[0][c] - r2, r4 = r2 - hd * K[6][c] - r3;
          let r5 = 0; for (let j = 0; j < 7; j++) r5 += DC[j] * K[j][c];
          r.push([y[c], r2, r3, r4, hd * r5]);
        }
        segs.push({ t0: t, h: h, r: r });
        t += h; y = Float64Array.from(yi); K[0].set(K[6]); steps++;
        h *= Math.min(10, Math.max(0.2, 0.9 * Math.pow(Math.max(err, 1e-10), -0.2)));
        if (stop && stop(t, y)) break;
      } else { h *= Math.max(0.2, 0.9 * Math.pow(err, -0.2)); rejected++; }
    }
    return { segs: segs, t: dir * t, truncated: false, steps: steps };
  }
  function dense(sol, ts) {  // rows omega, v1, theta, x, y at times ts (same sign as sol.t)
    const out = [[], [], [], [], []];
    let k = 0;
    for (const tt of ts) {
      const a = Math.abs(tt);
      while (k < sol.segs.length - 1 && a > sol.segs[k].t0 + sol.segs[k].h) k++;
      const s = sol.segs[k], th = (a - s.t0) / s.h;
      for (let c = 0; c < 5; c++) {
        const r = s.r[c];
        out[c].push(r[0] + th * (r[1] + (1 - th) * (r[2] + th * (r[3] + (1 - th) * r[4]))));
      }
    }
    return out;
  }
  function motionScales(S, om, v) {
    const h = energy(S, om, v), f = levelFrame(S, h), gap = S.a * S.a - f.c * f.c;
    return { h: h, f: f, gap: gap, rate: Math.sqrt(Math.abs(gap)) / (2 * f.sd) };
  }
  function trajectory(S, om, v, direction) {
    const m = motionScales(S, om, v), dir = direction === "backward" ? -1 : 1;
    let T, stop = null;
    const sub = S.E === 0 ? S.a !== 0 : m.gap > 0;
    if (m.h === 0 || Math.abs(sfun(S, om, v)) <= ON_LINE_RTOL * (Math.abs(S.L1 * om) + Math.abs(S.Z * v) + Math.abs(S.a))) {
      T = om !== 0 ? 2 * Math.PI / Math.abs(om) : 10;  // an equilibrium: one turn of its circle
    } else if (sub) {
      T = 2 * (S.E === 0 ? 2 * Math.PI * m.f.sd / Math.abs(S.a) : Math.PI / m.rate);  // two periods
    } else {
      const rate = m.rate > 0 ? m.rate : Math.abs(S.a) / m.f.sd || 1, scale = Math.abs(S.a) + m.f.c;
      T = 80 / rate;
      let reached = -1;
      stop = (t, y) => {  // near the limit circle: then one more turn of it
        if (reached < 0 && t > 1 / rate && Math.abs(sfun(S, y[0], y[1])) <= 1e-8 * scale)
          reached = t + Math.min(y[0] !== 0 ? 2 * Math.PI / Math.abs(y[0]) : 2 / rate, 6 / rate);
        return reached >= 0 && t >= reached;
      };
    }
    const sol = integrate(S, [om, v, 0, 0, 0], dir * T, stop);
    const ts = linspace(0, sol.t, SAMPLES), rows = dense(sol, ts);
    return { omega0: om, v10: v, direction: dir > 0 ? "forward" : "backward", t: ts,
             omega: rows[0], v1: rows[1], theta: rows[2], x: rows[3], y: rows[4],
             steps: sol.steps, truncated: sol.truncated, sol: sol };
  }

  // ---- readouts: the library's closed forms (analysis/exact.py, planar.py, regions.py) ---
  function limitDenominator(x, maxDen) {  // Python's Fraction(x).limit_denominator(maxDen)
    let k = 0, m = x;
    while (!Number.isInteger(m)) { m *= 2; k++; }
    let n = BigInt(m), d = 2n ** BigInt(k);
    const den = d, big = BigInt(maxDen);
    if (d <= big) return [Number(n), Number(d)];
    let p0 = 0n, q0 = 1n, p1 = 1n, q1 = 0n;
    for (;;) {
      const a = n >= 0n ? n / d : -((-n + d - 1n) / d), q2 = q0 + a * q1;  // floor division
      if (q2 > big) break;
      [p0, q0, p1, q1] = [p1, q1, p0 + a * p1, q2];
      [n, d] = [d, n - a * d];
    }
    const kk = (big - q0) / q1;
    if (2n * d * (q0 + kk * q1) <= den) return [Number(p1), Number(q1)];
    return [Number(p0 + kk * p1), Number(q0 + kk * q1)];
  }
  function readouts(S, om, v) {
    const m = motionScales(S, om, v), label = regionLabel(S, om, v);
    const out = { omega: om, v1: v, h: m.h, region: label ? LABELS[label - 1] : null, period: null,
                  delta_theta: null, planar_motion: null, r_plus: null, r_minus: null,
                  same_direction: null, cusps: null, regime: null };
    const s = sfun(S, om, v);
    out.regime = S.E === 0 || m.gap > 0 ? "subcritical" : (Math.abs(m.h - S.h0) <= CRITICAL_RTOL * S.h0 ? "critical" : "supercritical");
    if (!label) {
      const eq = Math.abs(s) <= ON_LINE_RTOL * (Math.abs(S.L1 * om) + Math.abs(S.Z * v) + Math.abs(S.a));
      out.boundary = eq ? "equilibrium" : ["h0", "h1", "h2"].find((n) => Math.abs(m.h - S[n]) <= CRITICAL_RTOL * S[n]) || "boundary";
      out.motion = eq ? "a relative equilibrium: the contact point runs on a circle" : "on a separatrix";
      return out;
    }
    // cusps: the points of the level with v1 = 0 on the orbit (regions.py _cusps)
    const w0 = Math.sqrt(2 * m.h / S.J), ends = [sfun(S, w0, 0), sfun(S, -w0, 0)];
    if (out.regime === "subcritical") {
      out.cusps = ends.filter((x) => x !== 0).length;
      if (S.E === 0) { out.period = 2 * Math.PI * m.f.sd / Math.abs(S.a); out.delta_theta = 0; }
      else {
        const root = Math.sqrt(m.gap), P = S.M * S.L1 + S.L2 * S.Z;
        out.period = Math.PI / m.rate;
        out.delta_theta = -4 * Math.PI * Math.sign(S.a) * P * m.h / (m.f.sd * root * (root + Math.abs(S.a)));
      }
      const nu = out.delta_theta / (2 * Math.PI), fr = limitDenominator(nu, 1000);
      const rational = Math.abs(nu - fr[0] / fr[1]) <= 1e-9 * Math.abs(nu);
      if (rational && fr[1] === 1) {  // the shift of one period decides (planar.py classify)
        const sol = integrate(S, [om, v, 0, 0, 0], out.period, null), z = dense(sol, [out.period]);
        const scale = out.period * Math.max(Math.abs(om), Math.abs(v), m.f.r / Math.sqrt(S.M));
        out.planar_motion = Math.hypot(z[3][0], z[4][0]) > 1e-9 * scale ? "unbounded" : "periodic";
      } else out.planar_motion = rational ? "annulus-periodic" : "annulus-dense";
      out.motion = { "annulus-dense": "the path fills an annulus", "annulus-periodic": "a periodic path in an annulus",
                     unbounded: "the path drifts away", periodic: "a closed path" }[out.planar_motion];
    } else {
      const eqs = levelEquilibria(S, m.h), plus = eqs[0], minus = eqs[eqs.length - 1];
      const rad = (e) => (e.omega === 0 ? (e.v1 !== 0 ? Math.sign(e.v1) * Infinity : 0) : e.v1 / e.omega);
      out.r_plus = rad(plus); out.r_minus = rad(minus);
      out.same_direction = plus.omega === 0 || minus.omega === 0 ? null : (plus.omega > 0) === (minus.omega > 0);
      const branch = Math.sign(s);
      out.cusps = ends.filter((x) => Math.sign(x) === branch).length;
      out.motion = "from the circle r− (t → −∞) to the circle r+ (t → +∞), " +
        (out.same_direction === null ? "one of them straight" : out.same_direction ? "same direction" : "opposite directions");
    }
    return out;
  }

  // ---- state of the view -----------------------------------------------------------------
  const start = DATA.body ? { angle: DATA.body.angle, r: DATA.body.contact[0], s: DATA.body.contact[1], kappa: DATA.body.kappa } : {};
  const st = { params: Object.assign({}, start), points: [], direction: "forward", tab: "phase", relative: false };
  let model = libraryModel(), traces = [];
  const $ = (id) => document.getElementById(id);

  function setModel() {
    const same = DATA.body ? ["angle", "r", "s", "kappa"].every((k) => st.params[k] === start[k]) : true;
    model = same ? libraryModel() : computeModel(sleighFromParams(st.params));
  }
  function recompute() {
    traces = st.points.map((p) => trajectory(model.sleigh, p[0], p[1], p[2]));
  }
  function addPoint(om, v) {
    st.points.push([om, v, st.direction]);
    traces.push(trajectory(model.sleigh, om, v, st.direction));
    changed();
  }
  function changed() {
    writeHash(); draw(); showReadouts(); if (st.tab === "flow") drawFlow();
  }

  // ---- drawing ---------------------------------------------------------------------------
  const M = { l: 58, r: 14, t: 26, b: 44 };
  function setup(canvas) {
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr)) { canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr); }
    const g = canvas.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
    return { g: g, w: w, h: h };
  }
  function axes(c, x0, x1, y0, y1, xl, yl, title) {
    const pw = c.w - M.l - M.r, ph = c.h - M.t - M.b;
    return { c: c, x0: x0, x1: x1, y0: y0, y1: y1, pw: pw, ph: ph, xl: xl, yl: yl, title: title,
             X: (x) => M.l + (x - x0) / (x1 - x0) * pw, Y: (y) => M.t + (y1 - y) / (y1 - y0) * ph,
             inv: (px, py) => [x0 + (px - M.l) / pw * (x1 - x0), y1 - (py - M.t) / ph * (y1 - y0)] };
  }
  function ticks(a, b) {
    const span = b - a, step0 = Math.pow(10, Math.floor(Math.log10(span / 5))), out = [];
    const step = [1, 2, 5, 10].map((k) => k * step0).find((s) => span / s <= 7);
    for (let v = Math.ceil(a / step) * step; v <= b + 1e-9 * span; v += step) out.push(Math.abs(v) < 1e-12 * span ? 0 : v);
    return out;
  }
  function frame(ax) {
    const g = ax.c.g;
    g.save(); g.strokeStyle = "#222"; g.lineWidth = 1; g.strokeRect(M.l, M.t, ax.pw, ax.ph);
    g.fillStyle = "#222"; g.font = "11px sans-serif"; g.textAlign = "center"; g.textBaseline = "top";
    const fmt = (v) => +v.toPrecision(4) + "";
    for (const v of ticks(ax.x0, ax.x1)) { const x = ax.X(v); g.fillText(fmt(v), x, M.t + ax.ph + 4); g.fillRect(x, M.t + ax.ph, 1, 4); }
    g.textAlign = "right"; g.textBaseline = "middle";
    for (const v of ticks(ax.y0, ax.y1)) { const y = ax.Y(v); g.fillText(fmt(v), M.l - 6, y); g.fillRect(M.l - 4, y, 4, 1); }
    g.font = "13px sans-serif"; g.textAlign = "center"; g.textBaseline = "bottom";
    g.fillText(ax.xl, M.l + ax.pw / 2, ax.c.h - 4); g.fillText(ax.title, M.l + ax.pw / 2, M.t - 6);
    g.save(); g.translate(14, M.t + ax.ph / 2); g.rotate(-Math.PI / 2); g.textBaseline = "middle"; g.fillText(ax.yl, 0, 0); g.restore();
    g.restore();
  }
  function clip(ax) { const g = ax.c.g; g.save(); g.beginPath(); g.rect(M.l, M.t, ax.pw, ax.ph); g.clip(); }
  function polyline(ax, xs, ys, style, width, dash) {
    const g = ax.c.g;
    g.beginPath(); g.strokeStyle = style; g.lineWidth = width; g.setLineDash(dash || []);
    for (let i = 0; i < xs.length; i++) (i ? g.lineTo : g.moveTo).call(g, ax.X(xs[i]), ax.Y(ys[i]));
    g.stroke(); g.setLineDash([]);
  }
  function dot(ax, x, y, fill, edge, rad) {
    const g = ax.c.g; g.beginPath(); g.arc(ax.X(x), ax.Y(y), rad || 4, 0, 2 * Math.PI);
    g.fillStyle = fill; g.fill(); g.strokeStyle = edge; g.lineWidth = 1.3; g.stroke();
  }
  function regionCentres(reg) {  // the cell of each region farthest from the others (chamfer)
    const n = reg.n, L = reg.labels, d = new Float32Array(n * n), best = {};
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) {
      const k = i * n + j, lab = L[k];
      let v = Math.min(i, j, n - 1 - i, n - 1 - j) + 1;
      if (i > 0) v = Math.min(v, L[k - n] === lab ? d[k - n] + 1 : 1);
      if (j > 0) v = Math.min(v, L[k - 1] === lab ? d[k - 1] + 1 : 1);
      d[k] = v;
    }
    for (let i = n - 1; i >= 0; i--) for (let j = n - 1; j >= 0; j--) {
      const k = i * n + j, lab = L[k];
      if (i < n - 1) d[k] = Math.min(d[k], L[k + n] === lab ? d[k + n] + 1 : 1);
      if (j < n - 1) d[k] = Math.min(d[k], L[k + 1] === lab ? d[k + 1] + 1 : 1);
      if (lab > 0 && (!best[lab] || d[k] > best[lab][2])) best[lab] = [i, j, d[k]];
    }
    return best;
  }
  let phaseAxes = null;
  function draw() {
    const c = setup($("phase")), win = model.window;
    const ax = axes(c, -win[0], win[0], -win[1], win[1], "ω", "v₁", "phase plane (ω, v₁)");
    phaseAxes = ax;
    const g = c.g, reg = model.regions, n = reg.n, note = regionsNote(model);
    const om = (j) => -win[0] + 2 * win[0] * j / (n - 1), vv = (i) => -win[1] + 2 * win[1] * i / (n - 1);
    clip(ax);
    const present = reg.labels.some((x) => x > 0);
    if (present) {
      const img = document.createElement("canvas"); img.width = n; img.height = n;
      const ig = img.getContext("2d"), data = ig.createImageData(n, n);
      for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) {
        const lab = reg.labels[i * n + j], col = lab ? COLOURS[lab - 1] : "#ffffff", k = ((n - 1 - i) * n + j) * 4;
        data.data[k] = parseInt(col.slice(1, 3), 16); data.data[k + 1] = parseInt(col.slice(3, 5), 16);
        data.data[k + 2] = parseInt(col.slice(5, 7), 16); data.data[k + 3] = 255;
      }
      ig.putImageData(data, 0, 0);
      g.imageSmoothingEnabled = false;
      const hx = win[0] / (n - 1), hy = win[1] / (n - 1);  // cells centred on the grid points
      g.drawImage(img, ax.X(-win[0] - hx), ax.Y(win[1] + hy), ax.X(win[0] + hx) - ax.X(-win[0] - hx), ax.Y(-win[1] - hy) - ax.Y(win[1] + hy));
    }
    polyline(ax, [-win[0], win[0]], [0, 0], "#999", 0.6); polyline(ax, [0, 0], [-win[1], win[1]], "#999", 0.6);
    for (const l of model.levels) if (l.name === null) polyline(ax, l.omega, l.v1, "#1f77b4", 1);
    for (const l of model.levels) if (l.name !== null) polyline(ax, l.omega, l.v1, "#000", 1.4, l.name === "h0" ? [] : [6, 4]);
    if (model.ell) polyline(ax, model.ell[0], model.ell[1], "#d62728", 1.4);
    if (present) {
      g.font = "bold 13px sans-serif"; g.fillStyle = "#222"; g.textAlign = "center"; g.textBaseline = "middle";
      const cen = regionCentres(reg);
      for (const lab in cen) g.fillText(LABELS[lab - 1], ax.X(om(cen[lab][1])), ax.Y(vv(cen[lab][0])));
    } else {
      g.font = "14px sans-serif"; g.fillStyle = "#a00"; g.textAlign = "center";
      g.fillText("no regions for this sleigh", M.l + ax.pw / 2, M.t + 20);
    }
    for (const e of model.equilibria) {
      if (e.stable === null) { dot(ax, e.omega, e.v1, "#fff", "#d62728", 4.5); const gg = g; gg.beginPath(); gg.arc(ax.X(e.omega), ax.Y(e.v1), 4.5, Math.PI / 2, 3 * Math.PI / 2); gg.fillStyle = "#d62728"; gg.fill(); }
      else dot(ax, e.omega, e.v1, e.stable ? "#d62728" : "#fff", "#d62728", 4);
    }
    traces.forEach((tr, k) => {
      polyline(ax, tr.omega, tr.v1, TRACE[k % TRACE.length], 2);
      dot(ax, tr.omega0, tr.v10, "#000", "#000", 2.5);
    });
    g.restore();
    g.font = "13px sans-serif"; g.fillStyle = "#000"; g.textAlign = "left"; g.textBaseline = "bottom";
    for (const l of model.levels) if (l.name !== null) {
      let k = 0; l.v1.forEach((v, i) => { if (v > l.v1[k]) k = i; });
      const x = ax.X(l.omega[k]) + 3, y = ax.Y(l.v1[k]) - 2;
      if (y > M.t + 10) g.fillText("h" + "₀₁₂"[+l.name[1]], x, y);
    }
    frame(ax);
    $("regions-note").textContent = note;
    $("regions-note").hidden = !note;
    drawPath();
  }
  function outlineFin(p) {  // the outline in the fin frame at the sliders' contact and angle
    const b = DATA.body, c = Math.cos(p.angle), s = Math.sin(p.angle), xs = [], ys = [];
    for (let i = 0; i < b.outline[0].length; i++) {
      const x = b.outline[0][i] - p.r, y = b.outline[1][i] - p.s;
      xs.push(c * x + s * y); ys.push(-s * x + c * y);
    }
    return [xs, ys];
  }
  function drawPath() {
    const c = setup($("path"));
    let bx = [-1, 1], by = [-1, 1];
    const out = DATA.body ? outlineFin(st.params) : null, poses = [];
    const last = traces[traces.length - 1];
    if (last) for (let q = 0; q < 5; q++) poses.push(Math.round(q * (last.t.length - 1) / 4));
    const placed = poses.map((i) => {
      if (!out) return null;
      const th = last.theta[i], cs = Math.cos(th), sn = Math.sin(th);
      return [out[0].map((x, k) => last.x[i] + cs * x - sn * out[1][k]), out[0].map((x, k) => last.y[i] + sn * x + cs * out[1][k])];
    });
    const all = [];
    traces.forEach((tr) => all.push([tr.x, tr.y]));
    placed.forEach((p) => p && all.push(p));
    if (all.length) {
      bx = [Infinity, -Infinity]; by = [Infinity, -Infinity];
      for (const [xs, ys] of all) for (let i = 0; i < xs.length; i++) {
        bx = [Math.min(bx[0], xs[i]), Math.max(bx[1], xs[i])]; by = [Math.min(by[0], ys[i]), Math.max(by[1], ys[i])];
      }
    }
    // equal aspect
    const pw = c.w - M.l - M.r, ph = c.h - M.t - M.b, cx = (bx[0] + bx[1]) / 2, cy = (by[0] + by[1]) / 2;
    const half = 0.55 * Math.max((bx[1] - bx[0]) / pw, (by[1] - by[0]) / ph, 1e-9);
    const ax = axes(c, cx - half * pw, cx + half * pw, cy - half * ph, cy + half * ph, "x", "y", "path of the contact point");
    clip(ax);
    placed.forEach((p, q) => {
      if (!p) return;
      const g = c.g; g.beginPath();
      for (let i = 0; i < p[0].length; i++) (i ? g.lineTo : g.moveTo).call(g, ax.X(p[0][i]), ax.Y(p[1][i]));
      g.closePath(); g.fillStyle = "rgba(150,150,150,0.35)"; g.fill(); g.strokeStyle = "#444"; g.lineWidth = 1; g.stroke();
      const i = poses[q], th = last.theta[i], fin = 0.12 * (DATA.body.size || 1);
      polyline(ax, [last.x[i] - fin * Math.cos(th), last.x[i] + fin * Math.cos(th)], [last.y[i] - fin * Math.sin(th), last.y[i] + fin * Math.sin(th)], "#000", 2.5);
    });
    traces.forEach((tr, k) => polyline(ax, tr.x, tr.y, TRACE[k % TRACE.length], 1.6));
    c.g.restore();
    frame(ax);
  }
  const fmt = (x, d) => (x === null || x === undefined ? "—" : typeof x === "number" ? (isFinite(x) ? +x.toPrecision(d || 8) + "" : (x > 0 ? "∞" : "−∞")) : String(x));
  let shown = null;
  function showReadouts() {
    const last = traces[traces.length - 1], rows = $("readouts");
    shown = last ? Object.assign(readouts(model.sleigh, last.omega0, last.v10), { direction: last.direction, t_end: last.t[last.t.length - 1], steps: last.steps, truncated: last.truncated }) : null;
    const S = model.sleigh;
    const items = [["h0, h1, h2", [S.h0, S.h1, S.h2].map((x) => fmt(x, 6)).join(", ")]];
    if (shown) items.push(["state (ω, v₁)", fmt(shown.omega) + ", " + fmt(shown.v1)], ["energy h", fmt(shown.h)],
      ["region", shown.region || "on " + shown.boundary], ["motion", shown.motion],
      ...(shown.period !== null ? [["period T", fmt(shown.period)], ["Δθ", fmt(shown.delta_theta)], ["planar motion", shown.planar_motion]] : []),
      ...(shown.r_plus !== null ? [["r+ (t → +∞)", fmt(shown.r_plus)], ["r− (t → −∞)", fmt(shown.r_minus)]] : []),
      ["cusps", fmt(shown.cusps)], ["integrated", shown.direction + " to t = " + fmt(shown.t_end, 6) + ", " + shown.steps + " steps" + (shown.truncated ? " (cut at the step budget)" : "")]);
    else items.push(["state", "click the phase plane to start a trajectory"]);
    rows.innerHTML = "";
    for (const [k, v] of items) {
      const tr = document.createElement("tr"), a = document.createElement("th"), b = document.createElement("td");
      a.textContent = k; b.textContent = v; tr.append(a, b); rows.append(tr);
    }
    api.readouts = shown;
  }

  // ---- the flow (plotting/flow.py): psi = sum_i xi_i psi_i + kappa psi_kappa, shape frame --
  let flowFields = null;
  function decode(b64) {
    const raw = atob(b64), buf = new ArrayBuffer(raw.length), u8 = new Uint8Array(buf);
    for (let i = 0; i < raw.length; i++) u8[i] = raw.charCodeAt(i);
    return new Float64Array(buf);
  }
  function flowPsi() {
    const F = DATA.flow;
    if (!flowFields) flowFields = F.fields.map(decode);
    const last = traces[traces.length - 1], p = st.params;
    const om = last ? last.omega0 : 0, v = last ? last.v10 : 0;
    // shape-frame velocity of the shape frame's origin: xi_shape = Ad^-1 xi_fin (se2.py)
    const Ai = frameInverse([p.r, p.s], p.angle), xi = [om, v, 0].map((_, i) => Ai[i][0] * om + Ai[i][1] * v);
    const n = F.n, psi = new Float64Array(n * n);
    for (let k = 0; k < n * n; k++) {
      let val = xi[0] * flowFields[0][k] + xi[1] * flowFields[1][k] + xi[2] * flowFields[2][k] + p.kappa * flowFields[3][k];
      if (st.relative) {
        const X = F.x0 + (F.x1 - F.x0) * (k % n) / (n - 1), Y = F.y0 + (F.y1 - F.y0) * Math.floor(k / n) / (n - 1);
        val -= xi[1] * Y - xi[2] * X - 0.5 * xi[0] * (X * X + Y * Y);
      }
      psi[k] = val;
    }
    return { psi: psi, xi: xi, state: [om, v] };
  }
  function drawFlow() {
    const c = setup($("flow"));
    if (!DATA.flow) {
      c.g.fillStyle = "#a00"; c.g.font = "14px sans-serif";
      c.g.fillText("no flow: " + (DATA.flow_note || "this sleigh has no body"), 20, 40); return;
    }
    const F = DATA.flow, n = F.n, f = flowPsi(), psi = f.psi;
    const pw = c.w - M.l - M.r, ph = c.h - M.t - M.b, half = 0.5 * Math.max((F.x1 - F.x0) / pw, (F.y1 - F.y0) / ph);
    const cx = (F.x0 + F.x1) / 2, cy = (F.y0 + F.y1) / 2;
    const ax = axes(c, cx - half * pw, cx + half * pw, cy - half * ph, cy + half * ph, "x (body frame)", "y",
      (st.relative ? "flow relative to the body" : "absolute flow") + " at ω = " + fmt(f.state[0], 4) + ", v₁ = " + fmt(f.state[1], 4));
    const vals = Array.from(psi).filter(isFinite).sort((a, b) => a - b), levels = [];
    for (let q = 1; q <= 40; q++) { const v = vals[Math.floor(q / 41 * (vals.length - 1))]; if (!levels.length || v > levels[levels.length - 1]) levels.push(v); }
    const g = c.g; clip(ax); g.strokeStyle = "#1f77b4"; g.lineWidth = 0.8; g.beginPath();
    const X = (j) => F.x0 + (F.x1 - F.x0) * j / (n - 1), Y = (i) => F.y0 + (F.y1 - F.y0) * i / (n - 1);
    for (const lev of levels) for (let i = 0; i < n - 1; i++) for (let j = 0; j < n - 1; j++) {  // marching squares
      const v = [psi[i * n + j], psi[i * n + j + 1], psi[(i + 1) * n + j + 1], psi[(i + 1) * n + j]];
      if (!v.every(isFinite)) continue;
      const P = [[X(j), Y(i)], [X(j + 1), Y(i)], [X(j + 1), Y(i + 1)], [X(j), Y(i + 1)]], cut = [];
      for (let e = 0; e < 4; e++) {
        const a = v[e] - lev, b = v[(e + 1) % 4] - lev;
        if ((a < 0) !== (b < 0)) { const t = a / (a - b), p0 = P[e], p1 = P[(e + 1) % 4]; cut.push([p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])]); }
      }
      for (let e = 0; e + 1 < cut.length; e += 2) { g.moveTo(ax.X(cut[e][0]), ax.Y(cut[e][1])); g.lineTo(ax.X(cut[e + 1][0]), ax.Y(cut[e + 1][1])); }
    }
    g.stroke();
    const b = DATA.body; g.beginPath();
    for (let i = 0; i < b.outline[0].length; i++) (i ? g.lineTo : g.moveTo).call(g, ax.X(b.outline[0][i]), ax.Y(b.outline[1][i]));
    g.closePath(); g.fillStyle = "#bbb"; g.fill(); g.strokeStyle = "#333"; g.stroke();
    polyline(ax, [st.params.r, st.params.r + 0.25 * b.size * Math.cos(st.params.angle)], [st.params.s, st.params.s + 0.25 * b.size * Math.sin(st.params.angle)], "#000", 2.5);
    g.restore(); frame(ax);
    api.flow = { xi: f.xi, state: f.state, relative: st.relative, levels: levels.length };
  }

  // ---- the address: parameters, clicked states and toggles in the hash -------------------
  function writeHash() {
    const q = new URLSearchParams();
    if (DATA.body) for (const k of ["angle", "r", "s", "kappa"]) q.set(k, String(st.params[k]));
    q.set("dir", st.direction); q.set("tab", st.tab); q.set("rel", st.relative ? "1" : "0");
    if (st.points.length) q.set("pts", st.points.map((p) => p[0] + "," + p[1] + "," + p[2][0]).join(";"));
    const h = "#" + q.toString();
    if (location.hash !== h) history.replaceState(null, "", h);
  }
  function readHash() {
    const q = new URLSearchParams(location.hash.slice(1));
    const p = Object.assign({}, start);
    if (DATA.body) for (const k of ["angle", "r", "s", "kappa"]) { const v = parseFloat(q.get(k)); if (isFinite(v)) p[k] = v; }
    st.params = p;
    st.direction = ["forward", "backward"].includes(q.get("dir")) ? q.get("dir") : "forward";
    st.tab = q.get("tab") === "flow" ? "flow" : "phase";
    st.relative = q.get("rel") === "1";
    st.points = (q.get("pts") || "").split(";").filter(Boolean).map((x) => x.split(","))
      .filter((x) => x.length === 3 && isFinite(+x[0]) && isFinite(+x[1]))
      .map((x) => [+x[0], +x[1], x[2] === "b" ? "backward" : "forward"]);
  }
  function syncControls() {
    for (const k of ["angle", "r", "s", "kappa"]) if (DATA.body) { $("in-" + k).value = st.params[k]; $("val-" + k).textContent = fmt(st.params[k], 6); }
    $("direction").value = st.direction; $("relative").checked = st.relative;
    for (const t of ["phase", "flow"]) { $("tab-" + t).classList.toggle("on", st.tab === t); $("pane-" + t).hidden = st.tab !== t; }
  }
  function restore() {
    readHash(); syncControls(); setModel(); recompute(); changed();
  }

  // ---- export ------------------------------------------------------------------------------
  function csv() {
    const lines = ["trajectory,direction,t,omega,v1,theta,x,y"];
    traces.forEach((tr, k) => { for (let i = 0; i < tr.t.length; i++) lines.push([k + 1, tr.direction, tr.t[i], tr.omega[i], tr.v1[i], tr.theta[i], tr.x[i], tr.y[i]].join(",")); });
    return lines.join("\n") + "\n";
  }
  function png() {
    const panes = st.tab === "flow" ? [$("flow")] : [$("phase"), $("path")];
    const out = document.createElement("canvas");
    out.width = panes.reduce((a, p) => a + p.width, 0); out.height = Math.max(...panes.map((p) => p.height));
    const g = out.getContext("2d"); g.fillStyle = "#fff"; g.fillRect(0, 0, out.width, out.height);
    let x = 0; for (const p of panes) { g.drawImage(p, x, 0); x += p.width; }
    return out.toDataURL("image/png");
  }
  function download(name, url) { const a = document.createElement("a"); a.href = url; a.download = name; document.body.append(a); a.click(); a.remove(); }

  // ---- the check against the library's own samples ----------------------------------------
  function checkReference(ref) {
    const S = libraryModel().sleigh;
    const sol = integrate(S, [ref.omega0, ref.v10, 0, 0, 0], ref.t[ref.t.length - 1], null);
    const rows = dense(sol, ref.t), lib = [ref.omega, ref.v1, ref.theta, ref.x, ref.y];
    let worst = 0;
    lib.forEach((col, c) => {
      const scale = Math.max(...col.map(Math.abs), 1e-300);
      col.forEach((v, i) => { worst = Math.max(worst, Math.abs(rows[c][i] - v) / scale); });
    });
    return { region: ref.region, direction: ref.direction, max_relative_error: worst };
  }

  const api = window.hydrosleigh = {
    ready: false, data: DATA, get params() { return Object.assign({}, st.params); },
    get model() { return model; }, get traces() { return traces; }, readouts: null, flow: null,
    toClient(om, v) { const r = $("phase").getBoundingClientRect(); return [r.left + phaseAxes.X(om), r.top + phaseAxes.Y(v)]; },
    computeModel: (p) => computeModel(sleighFromParams(p)), libraryModel: libraryModel,
    trajectory: (om, v, d) => trajectory(model.sleigh, om, v, d || "forward"), readoutsAt: (om, v) => readouts(model.sleigh, om, v),
    csv: csv, png: png, flowPsi: () => (DATA.flow ? Array.from(flowPsi().psi) : null), selfCheck: null,
  };

  // ---- wiring -------------------------------------------------------------------------------
  $("phase").addEventListener("click", (ev) => {
    const r = ev.currentTarget.getBoundingClientRect(), px = ev.clientX - r.left, py = ev.clientY - r.top;
    if (px < M.l || py < M.t || px > M.l + phaseAxes.pw || py > M.t + phaseAxes.ph) return;
    const p = phaseAxes.inv(px, py); addPoint(p[0], p[1]);
  });
  if (DATA.body) {
    const b = DATA.body, reach = 1.25 * b.reach, kmax = Math.max(10, 2 * Math.abs(b.kappa));
    const ranges = { angle: [-Math.PI, Math.PI, 0.001], r: [-reach, reach, reach / 1000], s: [-reach, reach, reach / 1000], kappa: [-kmax, kmax, kmax / 1000] };
    for (const k in ranges) {
      const el = $("in-" + k); [el.min, el.max, el.step] = ranges[k].map(String);
      el.addEventListener("input", () => { st.params[k] = parseFloat(el.value); $("val-" + k).textContent = fmt(st.params[k], 6); setModel(); recompute(); changed(); });
    }
  } else {
    for (const k of ["angle", "r", "s", "kappa"]) $("in-" + k).disabled = true;
    $("sliders-note").textContent = "The sleigh was given as a tensor ([sleigh]), with no body: the sliders, the outline and the flow need [body], [fin] and [fluid].";
  }
  $("direction").addEventListener("change", (e) => { st.direction = e.target.value; writeHash(); });
  $("relative").addEventListener("change", (e) => { st.relative = e.target.checked; writeHash(); drawFlow(); });
  $("undo").addEventListener("click", () => { st.points.pop(); traces.pop(); changed(); });
  $("reset").addEventListener("click", () => { history.replaceState(null, "", "#"); restore(); });
  $("export-csv").addEventListener("click", () => download("trajectories.csv", URL.createObjectURL(new Blob([csv()], { type: "text/csv" }))));
  $("export-png").addEventListener("click", () => download("explore.png", png()));
  for (const t of ["phase", "flow"]) $("tab-" + t).addEventListener("click", () => { st.tab = t; syncControls(); changed(); });
  window.addEventListener("hashchange", restore);
  window.addEventListener("resize", () => changed());
  restore();
  requestAnimationFrame(() => setTimeout(() => {  // the first frame is painted: interactive
    api.ready = true;
    api.readyAt = performance.now();
    const done = [];
    const next = () => {  // one reference trajectory a task, so that clicks go between them
      if (done.length < DATA.references.length) { done.push(checkReference(DATA.references[done.length])); setTimeout(next, 0); return; }
      api.selfCheck = done;
      const worst = Math.max(0, ...done.map((c) => c.max_relative_error));
      $("check").textContent = "Agreement with the library's samples (" + done.length + " reference trajectories, scipy DOP853 at rtol 1e-12): largest relative difference " + worst.toExponential(1) + ".";
    };
    next();
  }));
})();
