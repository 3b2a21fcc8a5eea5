#!/usr/bin/env python3
"""`unidyn sim` against an independent integration: Pinocchio's ABA integrated by SciPy's solve_ivp.

    sim_vs_pinocchio.py UNIDYN URDF [--keep]

UNIDYN is the `unidyn` executable, URDF models/space_robot_2arms.urdf (any URDF whose joints Pinocchio and unidyn
both read works). The robot is free-floating (Pinocchio: JointModelFreeFlyer at the URDF's root link; unidyn:
--base free-floating), without gravity and without joint torques, from a fixed non-trivial state over 1 s.

Checks, each a line on stdout and a non-zero exit status with a message on stderr when it fails:
  1. the two models agree: joint names, types, order and q/v indices (`unidyn info --json` against model.names and
     the joints' idx_q/idx_v), and `unidyn eval` at the initial state with τ = 0 (M, q̈, momentum, kinetic energy)
     matches Pinocchio's crba, aba, momentum and energy through the conversion below within EVAL_TOL (a wrong
     conversion shows here, before any integration);
  2. the reference is accurate: Pinocchio's trajectory integrated twice, in two different parameterisations of the
     base orientation (a local chart re-centred at every output row, DOP853 at rtol = atol = 1e-12, the reference;
     ambient quaternion coordinates, Radau at rtol = atol = 1e-11), the two within REF_TOL at every row;
  3. the reference conserves what it must: the spatial momentum (world frame, about the world origin) and the
     kinetic energy, within CONSERVATION_TOL (relative);
  4. unidyn's CSV (`t`, `q0`..., `v0`... selected by header name) at every 0.1 s row and at t = 1 s, converted to
     Pinocchio's conventions, within TOL = 1e-6 of the reference (the quaternion up to sign), and its `t` column is
     0, 0.1, ..., 1.

Conventions (include/unidyn/model/joint.hpp, include/unidyn/sim/state.hpp; Pinocchio's JointModelFreeFlyer):
  unidyn free joint   q = (position in parent, quaternion x y z w), v = [ω; v_lin] twist in body coordinates
  Pinocchio free-flyer q = (position in parent, quaternion x y z w), v = [v_lin; ω] in the LOCAL (body) frame
so q is the same vector and v swaps its first two triples; both give the velocity of the body origin in body
coordinates (ṗ = R v_lin). Revolute joints: the same angle and rate in both.
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

TOL = 1e-6                # unidyn against the reference, per component (absolute; all values are O(1))
REF_TOL = 1e-8            # the two reference integrations against each other
EVAL_TOL = 1e-9           # `unidyn eval` against Pinocchio at the initial state (M relative, the rest absolute)
CONSERVATION_TOL = 1e-9   # momentum and energy drift of the reference, relative to max(1, |initial|)
DURATION = 1.0
OUTPUT_STEP = 0.1
ROWS = 11                 # t = 0, 0.1, ..., 1


def fail(msg):
    print(f"sim_vs_pinocchio: FAILED: {msg}", file=sys.stderr)
    sys.exit(1)


# ---- the model and the initial state (Pinocchio's conventions) ------------------------------------------------

def load_model(urdf):
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    model.gravity = pin.Motion.Zero()  # free-floating in space
    return model


def quat_from_axis_angle(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([math.sin(angle / 2) * a, [math.cos(angle / 2)]])  # x y z w


def initial_state(model):
    """A fixed state: base away from the origin and rotated 0.7 rad about (1, -2, 3), a base twist, the joints at
    0.3-1 rad (alternating signs, inside every limit) moving at 0.2-0.5 rad/s. Pinocchio's conventions. Without
    torques the light wrist links pick up speed (up to about 6 rad/s by t = 1 s); no joint reaches a limit."""
    q = np.zeros(model.nq)
    v = np.zeros(model.nv)
    q[0:3] = [0.3, -0.2, 0.15]
    q[3:7] = quat_from_axis_angle([1.0, -2.0, 3.0], 0.7)
    v[0:3] = [0.05, -0.08, 0.04]    # v_lin (body frame)
    v[3:6] = [0.12, -0.2, 0.15]     # ω (body frame)
    nj = model.nv - 6
    for k in range(nj):
        sign = 1.0 if k % 2 == 0 else -1.0
        q[7 + k] = sign * (0.3 + 0.7 * ((0.618034 * (k + 1)) % 1.0))
        v[6 + k] = -sign * (0.2 + 0.3 * ((0.414214 * (k + 1)) % 1.0))
    return q, v


def check_limits(model, qs):
    """Every joint inside its URDF limits at every row (neither side enforces them, but a trajectory through a
    limit would not be the robot's)."""
    for j in range(2, model.njoints):
        iq = model.joints[j].idx_q
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if not np.all((qs[:, iq] > lo) & (qs[:, iq] < hi)):
            fail(f"joint {model.names[j]} leaves its limits [{lo}, {hi}]: {qs[:, iq].tolist()}")


# ---- Pinocchio's dynamics -----------------------------------------------------------------------------------

def quat_rate(quat, w):
    """½ quat ⊗ (0, ω) for quat = (x y z w) and a body angular velocity ω: (½(s ω + u × ω), −½ u·ω)."""
    u, s = quat[:3], quat[3]
    return np.concatenate([0.5 * (s * w + np.cross(u, w)), [-0.5 * u.dot(w)]])


class Reference:
    """The ODE ẋ = [q̇; aba(q, v, 0)] of the Pinocchio model, in two parameterisations of the free-flyer's
    orientation:
      chart    x = [δ; v] with q = integrate(q_c, δ) (Pinocchio's exponential map, δ ∈ ℝ^nv, about a centre q_c
               re-set to the current configuration at every output row, so |δ| stays small and the chart regular).
               integrate(q_c, δ + δ̇ dt) = integrate(q, J δ̇ dt) to first order with J = dIntegrate/dv (ARG1), so
               δ̇ = J⁻¹ v. The configuration stays exactly on the manifold (no normalisation, no drift), and the
               parameterisation shares nothing with unidyn's, which integrates the quaternion in ambient
               coordinates: this is the reference.
      ambient  x = [q; v] with the quaternion's four coordinates (ṗ = R(q̂) v_lin, quat rate ½ quat ⊗ (0, ω),
               q̂ the normalised quaternion used for the dynamics); normalised when read out. The cross-check of
               the reference: a different parameterisation, integrator and tolerance, the same trajectory.
    """

    def __init__(self, model):
        self.model = model
        self.data = model.createData()
        self.tau = np.zeros(model.nv)
        self.nfev = 0

    def aba(self, q, v):
        self.nfev += 1
        return pin.aba(self.model, self.data, q, v, self.tau)

    def rhs_chart(self, qc):
        nv = self.model.nv

        def f(_t, x):
            d, v = x[:nv], x[nv:]
            q = pin.integrate(self.model, qc, d)
            J = pin.dIntegrate(self.model, qc, d, pin.ArgumentPosition.ARG1)
            return np.concatenate([np.linalg.solve(J, v), self.aba(q, v)])

        return f

    def rhs_ambient(self, _t, x):
        nq = self.model.nq
        q, v = x[:nq].copy(), x[nq:]
        quat = q[3:7]
        qn = q.copy()
        qn[3:7] = quat / np.linalg.norm(quat)
        qd = np.empty(nq)
        qd[0:3] = pin.Quaternion(qn[3:7]).matrix() @ v[0:3]  # pin.Quaternion(vec4) takes x y z w
        qd[3:7] = quat_rate(quat, v[3:6])
        qd[7:] = v[6:]
        return np.concatenate([qd, self.aba(qn, v)])

    def run_chart(self, q0, v0, times, rtol, atol, method="DOP853"):
        """States at `times` (times[0] the initial one): one solve_ivp per interval, each from a fresh chart."""
        nv = self.model.nv
        qs, vs = [q0.copy()], [v0.copy()]
        q, v = q0.copy(), v0.copy()
        for t0, t1 in zip(times[:-1], times[1:]):
            sol = solve_ivp(self.rhs_chart(q), (t0, t1), np.concatenate([np.zeros(nv), v]), method=method,
                            rtol=rtol, atol=atol)
            if not sol.success:
                fail(f"solve_ivp ({method}, chart) from t = {t0}: {sol.message}")
            x = sol.y[:, -1]
            q, v = pin.integrate(self.model, q, x[:nv]), x[nv:].copy()
            qs.append(q.copy())
            vs.append(v.copy())
        return np.array(qs), np.array(vs)

    def run_ambient(self, q0, v0, times, rtol, atol, method="Radau"):
        nq = self.model.nq
        sol = solve_ivp(self.rhs_ambient, (times[0], times[-1]), np.concatenate([q0, v0]), method=method,
                        t_eval=times, rtol=rtol, atol=atol)
        if not sol.success:
            fail(f"solve_ivp ({method}, ambient) : {sol.message}")
        qs, vs = sol.y[:nq].T.copy(), sol.y[nq:].T.copy()
        qs[:, 3:7] /= np.linalg.norm(qs[:, 3:7], axis=1, keepdims=True)
        return qs, vs

    def momentum(self, q, v):
        """The spatial momentum [linear; angular about the world origin] in world coordinates."""
        h = pin.computeCentroidalMomentum(self.model, self.data, q, v)  # about the COM, world axes
        c = self.data.com[0]
        return np.concatenate([h.linear, h.angular + np.cross(c, h.linear)])

    def energy(self, q, v):
        return pin.computeKineticEnergy(self.model, self.data, q, v)


# ---- errors in Pinocchio's conventions ------------------------------------------------------------------------

def state_errors(qa, va, qb, vb):
    """Per-group max absolute differences; the quaternion compared up to sign."""
    dq = qa[3:7] - qb[3:7]
    sq = qa[3:7] + qb[3:7]
    return {
        "base position": np.max(np.abs(qa[0:3] - qb[0:3])),
        "base quaternion": min(np.max(np.abs(dq)), np.max(np.abs(sq))),
        "joint angles": np.max(np.abs(qa[7:] - qb[7:])) if len(qa) > 7 else 0.0,
        "base v_lin": np.max(np.abs(va[0:3] - vb[0:3])),
        "base ω": np.max(np.abs(va[3:6] - vb[3:6])),
        "joint rates": np.max(np.abs(va[6:] - vb[6:])) if len(va) > 6 else 0.0,
    }


# ---- unidyn -------------------------------------------------------------------------------------------------

def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)}\n  exited with status {p.returncode}\n  stdout: {p.stdout.strip()}\n"
             f"  stderr: {p.stderr.strip()}")
    return p.stdout


class Layout:
    """unidyn's q and v index → Pinocchio's, from `unidyn info --json`, checked against the Pinocchio model."""

    def __init__(self, unidyn, urdf, model):
        info = json.loads(run([unidyn, "info", urdf, "--base", "free-floating", "--json"]))
        joints = info["joints"]
        self.nq, self.nv = info["nq"], info["nv"]
        if (self.nq, self.nv) != (model.nq, model.nv):
            fail(f"unidyn has nq {self.nq}, nv {self.nv}; Pinocchio {model.nq}, {model.nv}")
        self.q_to_pin = [-1] * self.nq
        self.v_to_pin = [-1] * self.nv
        names = []
        for j in joints:
            if j["nv"] == 0 and j["nq"] == 0:
                continue  # fixed joints: folded into their parent's body by Pinocchio
            if j["type"] == "free":
                pj = 1  # the free-flyer at the root link
                if model.joints[pj].shortname() != "JointModelFreeFlyer":
                    fail(f"Pinocchio's joint 1 is {model.joints[pj].shortname()}, not the free-flyer")
                if j["parent_body"] is not None or j["name"] != info["base_joint"] or info["base"] != "free-floating":
                    fail(f"unidyn's free joint '{j['name']}' moves body {j['body']} from {j['parent_body']} "
                         f"(base {info['base']}, base joint {info['base_joint']})")
                if pin_root_body(model) != j["body"]:
                    fail(f"the free joint moves {j['body']} in unidyn, {pin_root_body(model)} in Pinocchio")
            else:
                if j["name"] not in model.names:
                    fail(f"joint '{j['name']}' of unidyn is not in Pinocchio's model ({list(model.names)})")
                pj = model.getJointId(j["name"])
                short = model.joints[pj].shortname()
                if j["type"] != "revolute" or not short.startswith("JointModelR"):
                    fail(f"joint '{j['name']}': unidyn {j['type']}, Pinocchio {short} (this test handles "
                         "free and revolute joints)")
            pjm = model.joints[pj]
            if (pjm.nq, pjm.nv) != (j["nq"], j["nv"]):
                fail(f"joint '{j['name']}': unidyn nq {j['nq']}, nv {j['nv']}; Pinocchio {pjm.nq}, {pjm.nv}")
            for k in range(j["nq"]):
                self.q_to_pin[j["q_index"] + k] = pjm.idx_q + k  # free: (position, x y z w) in both
            for k in range(j["nv"]):  # free: [ω; v] → [v; ω]
                self.v_to_pin[j["v_index"] + k] = pjm.idx_v + ((k + 3) % 6 if j["type"] == "free" else k)
            names.append((j["name"], pj))
        if sorted(self.q_to_pin) != list(range(self.nq)) or sorted(self.v_to_pin) != list(range(self.nv)):
            fail(f"the index maps are not permutations: q {self.q_to_pin}, v {self.v_to_pin}")
        self.same_order = [pj for _, pj in names] == sorted(pj for _, pj in names)
        self.joint_names = [n for n, _ in names]

    def q_from_pin(self, qp):
        return np.array([qp[self.q_to_pin[i]] for i in range(self.nq)])

    def v_from_pin(self, vp):
        return np.array([vp[self.v_to_pin[i]] for i in range(self.nv)])

    def q_to_pin_vec(self, qu):
        qp = np.empty(self.nq)
        qp[self.q_to_pin] = qu
        return qp

    def v_to_pin_vec(self, vu):
        vp = np.empty(self.nv)
        vp[self.v_to_pin] = vu
        return vp


def pin_root_body(model):
    """The name of the URDF link Pinocchio's joint 1 (the free-flyer) carries."""
    for f in model.frames:
        if f.parentJoint == 1 and f.type == pin.FrameType.BODY:
            return f.name
    return None


def read_csv(path, nq, nv):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        fail(f"{path}: {len(rows)} lines, expected a header and {ROWS} rows")
    header = rows[0]
    col = {name: k for k, name in enumerate(header)}
    if len(col) != len(header):
        fail(f"{path}: repeated column names in the header {header}")
    want = ["t"] + [f"q{i}" for i in range(nq)] + [f"v{i}" for i in range(nv)]
    missing = [n for n in want if n not in col]
    if missing:
        fail(f"{path}: no column(s) {missing} in the header {header}")
    extra_qv = [n for n in header if n not in want and len(n) > 1 and n[0] in "qv" and n[1:].isdigit()]
    if extra_qv:
        fail(f"{path}: columns {extra_qv} beyond nq = {nq}, nv = {nv}")
    data = []
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            fail(f"{path}:{r}: {len(row)} fields, the header has {len(header)}")
        data.append([float(x) for x in row])
    data = np.array(data)
    t = data[:, col["t"]]
    q = data[:, [col[f"q{i}"] for i in range(nq)]]
    v = data[:, [col[f"v{i}"] for i in range(nv)]]
    others = {n: data[:, k] for n, k in col.items() if n not in want}
    return t, q, v, others


def worst(errors):
    """The largest of a dict of errors and its name; a NaN counts as infinite."""
    name = max(errors, key=lambda n: math.inf if math.isnan(errors[n]) else errors[n])
    return (math.inf if math.isnan(errors[name]) else errors[name]), name


def check_eval(unidyn, urdf, work, layout, ref, q0, v0):
    """`unidyn eval` at the initial state (τ = 0) against Pinocchio through the conversion: M, q̈ (ABA),
    momentum and kinetic energy. A wrong conversion shows here, before any integration."""
    model, data = ref.model, ref.data
    path = os.path.join(work, "eval_state.json")
    with open(path, "w") as f:
        json.dump({"q": layout.q_from_pin(q0).tolist(), "v": layout.v_from_pin(v0).tolist(),
                   "tau": [0.0] * model.nv}, f)
    out = json.loads(run([unidyn, "eval", urdf, "--base", "free-floating", "--state", path]))
    Mp = pin.crba(model, data, q0)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    M = np.array(out["M"], float)
    Mu = Mp[np.ix_(layout.v_to_pin, layout.v_to_pin)]
    h = ref.momentum(q0, v0)  # [linear; angular]; eval's is angular first
    errs = {
        "M": np.max(np.abs(M - Mu)) / max(1.0, np.max(np.abs(Mu))),
        "qdd": np.max(np.abs(layout.v_to_pin_vec(np.array(out["qdd"], float)) - ref.aba(q0, v0))),
        "momentum": np.max(np.abs(np.array(out["momentum"], float) - np.concatenate([h[3:], h[:3]]))),
        "kinetic_energy": abs(out["kinetic_energy"] - ref.energy(q0, v0)),
    }
    e, name = worst(errs)
    print("unidyn eval at the initial state against Pinocchio: " +
          ", ".join(f"{n} {x:.3g}" for n, x in errs.items()) + f" (tolerance {EVAL_TOL:g})")
    if not e <= EVAL_TOL:
        fail(f"unidyn eval and Pinocchio differ at the initial state: {name} by {errs[name]:.3g} > {EVAL_TOL:g} "
             "(the models or the conversion between their conventions differ)")


MOMENTUM_COLUMNS = ["momentum_ang_x", "momentum_ang_y", "momentum_ang_z", "momentum_lin_x", "momentum_lin_y",
                    "momentum_lin_z"]


def check_figures(ref, layout, t, qu, vu, others):
    """unidyn's momentum_* (world, about the origin, angular first) and kinetic_energy columns, where the CSV has
    them, against Pinocchio's at unidyn's own state of each row (the figures the CLI derives, not the trajectory)."""
    have_h = all(n in others for n in MOMENTUM_COLUMNS)
    have_e = "kinetic_energy" in others
    if not (have_h or have_e):
        print("note: the CSV has no momentum_* or kinetic_energy columns; not compared")
        return
    eh = ee = 0.0
    for k in range(len(t)):
        q, v = layout.q_to_pin_vec(qu[k]), layout.v_to_pin_vec(vu[k])
        if have_h:
            h = ref.momentum(q, v)
            hu = np.array([others[n][k] for n in MOMENTUM_COLUMNS])
            eh = max(eh, np.max(np.abs(hu - np.concatenate([h[3:], h[:3]]))) / max(1.0, np.max(np.abs(h))))
        if have_e:
            e = ref.energy(q, v)
            ee = max(ee, abs(others["kinetic_energy"][k] - e) / max(1.0, abs(e)))
    print(f"unidyn's CSV figures against Pinocchio's at its states: momentum {eh:.3g}"
          f"{'' if have_h else ' (no columns)'}, kinetic energy {ee:.3g}{'' if have_e else ' (no column)'} "
          f"(relative, tolerance {EVAL_TOL:g})")
    if not (eh <= EVAL_TOL and ee <= EVAL_TOL):
        fail(f"unidyn's momentum ({eh:.3g}) or kinetic energy ({ee:.3g}) columns differ from Pinocchio's at the "
             "same states")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("unidyn", help="the unidyn executable")
    ap.add_argument("urdf", help="models/space_robot_2arms.urdf")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory (its path is printed)")
    args = ap.parse_args()

    model = load_model(args.urdf)
    ref = Reference(model)
    q0, v0 = initial_state(model)
    times = np.array([k * OUTPUT_STEP for k in range(ROWS - 1)] + [DURATION])

    work = tempfile.mkdtemp(prefix="sim_vs_pinocchio.")
    try:
        # 1. the layouts, and the conversion through one evaluation of the dynamics
        layout = Layout(args.unidyn, args.urdf, model)
        identity_v = layout.v_to_pin[6:] == list(range(6, model.nv))
        print(f"models: nq {model.nq}, nv {model.nv}; unidyn's joints {layout.joint_names} "
              f"{'in Pinocchio order' if layout.same_order else 'in another order than Pinocchio'}; "
              f"q map {'identity' if layout.q_to_pin == list(range(model.nq)) else layout.q_to_pin}, "
              f"v map {layout.v_to_pin[:6]} + {'identity' if identity_v else layout.v_to_pin[6:]}")
        qu0, vu0 = layout.q_from_pin(q0), layout.v_from_pin(v0)
        if not (np.array_equal(layout.q_to_pin_vec(qu0), q0) and np.array_equal(layout.v_to_pin_vec(vu0), v0)):
            fail("the conversion to unidyn's conventions does not round-trip")
        check_eval(args.unidyn, args.urdf, work, layout, ref, q0, v0)

        # 2. the reference, twice
        t_start = time.perf_counter()
        ref.nfev = 0
        qr, vr = ref.run_chart(q0, v0, times, rtol=1e-12, atol=1e-12)
        t_chart, n_chart = time.perf_counter() - t_start, ref.nfev
        t_start = time.perf_counter()
        ref.nfev = 0
        qa, va = ref.run_ambient(q0, v0, times, rtol=1e-11, atol=1e-11)
        t_amb, n_amb = time.perf_counter() - t_start, ref.nfev
        ref_err = max(worst(state_errors(qr[k], vr[k], qa[k], va[k]))[0] for k in range(ROWS))
        print(f"reference: chart + DOP853 rtol = atol = 1e-12 ({n_chart} ABA calls, {t_chart:.2f} s); "
              f"ambient + Radau rtol = atol = 1e-11 ({n_amb} ABA calls, {t_amb:.2f} s); "
              f"max difference {ref_err:.3g} (tolerance {REF_TOL:g})")
        if not ref_err <= REF_TOL:
            fail(f"the two Pinocchio integrations differ by {ref_err:.3g} > {REF_TOL:g}: the reference is not "
                 "accurate")
        check_limits(model, qr)

        # 3. conservation
        h0, e0 = ref.momentum(q0, v0), ref.energy(q0, v0)
        dh = max(np.max(np.abs(ref.momentum(qr[k], vr[k]) - h0)) for k in range(ROWS)) / max(1.0, np.max(np.abs(h0)))
        de = max(abs(ref.energy(qr[k], vr[k]) - e0) for k in range(ROWS)) / max(1.0, abs(e0))
        print(f"reference: spatial momentum max |h_i| = {np.max(np.abs(h0)):.6g}, drift {dh:.3g}; kinetic energy "
              f"{e0:.6g}, drift {de:.3g} (relative, tolerance {CONSERVATION_TOL:g})")
        if not (dh <= CONSERVATION_TOL and de <= CONSERVATION_TOL):
            fail(f"the reference does not conserve momentum (drift {dh:.3g}) or energy (drift {de:.3g})")

        # 4. unidyn
        state_path = os.path.join(work, "state.json")
        csv_path = os.path.join(work, "out.csv")
        with open(state_path, "w") as f:
            json.dump({"q": qu0.tolist(), "v": vu0.tolist()}, f)  # repr: round-trips every double
        cmd = [args.unidyn, "sim", args.urdf, "--base", "free-floating", "--state", state_path, "--duration",
               f"{DURATION:g}", "--output-step", f"{OUTPUT_STEP:g}", "--method", "adams", "--rtol", "1e-12",
               "--atol", "1e-12", "--csv", csv_path, "--quiet"]
        t_start = time.perf_counter()
        run(cmd)
        t_sim = time.perf_counter() - t_start
        t, qu, vu, others = read_csv(csv_path, layout.nq, layout.nv)
    finally:
        if args.keep:
            print(f"temporary files kept in {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    print(f"unidyn sim --method adams --rtol 1e-12 --atol 1e-12: {t_sim:.2f} s, {len(t)} rows, further columns "
          f"{[n for n in others]}")
    if len(t) != ROWS or not np.all(np.abs(t - times) <= 1e-12):
        fail(f"unidyn's t column is {t.tolist()}, expected {times.tolist()}")
    if not (np.array_equal(qu[0], qu0) and np.array_equal(vu[0], vu0)):
        print(f"note: unidyn's first row differs from the state file by {np.max(np.abs(qu[0] - qu0)):.3g} (q), "
              f"{np.max(np.abs(vu[0] - vu0)):.3g} (v)")

    # per row, in Pinocchio's conventions
    names = list(state_errors(q0, v0, q0, v0))
    print(f"{'t':>4}  " + "  ".join(f"{n:>15}" for n in names) + f"  {'max':>9}")
    worst_e, worst_at = 0.0, ""
    for k in range(ROWS):
        e = state_errors(layout.q_to_pin_vec(qu[k]), layout.v_to_pin_vec(vu[k]), qr[k], vr[k])
        m, name = worst(e)
        if not m <= worst_e:
            worst_e, worst_at = m, f"t = {t[k]:g}, {name}"
        print(f"{t[k]:4.1f}  " + "  ".join(f"{e[n]:15.3e}" for n in names) + f"  {m:9.3e}")
    e_final = worst(state_errors(layout.q_to_pin_vec(qu[-1]), layout.v_to_pin_vec(vu[-1]), qr[-1], vr[-1]))
    print(f"final state (t = {t[-1]:g}): max error {e_final[0]:.3e} ({e_final[1]}); over all rows {worst_e:.3e} "
          f"({worst_at}); tolerance {TOL:g}")
    if not worst_e <= TOL:
        fail(f"unidyn's trajectory is {worst_e:.3g} from Pinocchio's ({worst_at}), more than {TOL:g}")
    check_figures(ref, layout, t, qu, vu, others)
    print("sim_vs_pinocchio: passed")


if __name__ == "__main__":
    main()
