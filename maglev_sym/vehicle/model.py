"""The vehicle's DAE: the multibody System plus magnets, gap control and speed holding.

Per magnet (REFERENCE sections 1 and 5): the gaps c, d and their rates at the magnet's own station
(magnet/gap.py), the force model of magnet/forces.py (nonlinear or linearised, per run), the circuit
equation for the coil current, and the gap controller of magnet/control.py acting on the voltage.
A magnet may be split into ``segments`` along its length, each with its own gap and force
(short-wavelength averaging); the coil is one circuit, driven by the segment-mean gap and rate.

Stations are algebraic variables. Each magnet segment and each side frame (for the LIM thrust) has
a station s, an algebraic variable with the equation x'(s) = 0 (REFERENCE section 1: the along-track
error driven to zero, here by IDAS's own Newton iteration). The track quantities there,
T(s) = (r, A_t, dr/ds, dA_t/ds, f, f'), come from the guideway lookup (guideway/export.py) and enter
the rest of the model as inputs of one SX function of (t, x, z, p, T). Why: the lookup indexes the
spline coefficients in p with a computed index, which only CasADi's MX can express; the SX part
then has a sparse Jacobian CasADi forms compactly, and the track enters the Jacobian only through
the chain rule d/ds = d/dT dT/ds. Deriving the whole DAE in MX instead made C files of several MB
per bogie (derivatives of every kernel call in many directions) that took minutes to compile.
(Until 2026-12 the 32 track values per station were algebraic variables too, with T - track(s) = 0:
192 of the bogie's 216 algebraic unknowns, which IDAS carried through every vector operation and
linear solve.)

Extra differential states per magnet: coil current i and the controller's integral state z.
Parameters: the System's, then ``magnet.*`` (one magnet design), ``control.*`` (one controller),
``drive.*`` (speed holding), then the guideway's packed track data as the unnamed tail of p.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ..codegen.model import ModelRecipe, load
from ..guideway.export import TrackExport
from ..magnet.control import VOLTAGE_CTRL_PAR, voltage_controller_kernel
from ..magnet.forces import MAGNET_PAR, magnet_kernel
from ..magnet.gap import gap_kernel
from ..multibody import kernels
from ..multibody.backend import CasadiBackend
from ..multibody.formulation import DAE, Formulation
from .builder import VehicleLayout

PACKAGES = ("symbolic", "multibody", "codegen", "magnet", "guideway/export.py", "guideway/spline.py",
            "vehicle/model.py", "vehicle/builder.py")
DRIVE_PAR = ("speed", "s0", "kp", "kd", "mass")
MAGNET_OUTPUTS = ("vertical", "lateral", "vertical_rate", "lateral_rate", "current", "voltage", "lift",
                  "guidance", "station", "acceleration")
TRACK_FIELDS = (("r", 3), ("R", 9), ("dr", 3), ("dR", 9), ("irr", 4), ("dirr", 4))
N_TRACK = sum(n for _, n in TRACK_FIELDS)


@dataclass(frozen=True)
class Station:
    name: str
    body: str
    point: tuple
    rail: int
    x: float  # nominal offset from the vehicle's scheduled station


class VehicleModel:
    """A vehicle layout as a generated model (recipe, DAE, compiled form)."""

    def __init__(self, layout: VehicleLayout, magnet_model: str = "nonlinear", segments: int = 1,
                 track: TrackExport | None = None):
        if magnet_model not in ("nonlinear", "linear"):
            raise ValueError(f"magnet_model must be 'nonlinear' or 'linear', got {magnet_model!r}")
        if not (isinstance(segments, int) and 1 <= segments <= 16):
            raise ValueError(f"segments must be an integer in [1, 16], got {segments!r}")
        self.layout = layout
        self.magnet_model = magnet_model
        self.segments = segments
        self.track = track or TrackExport()
        suffix = "" if (magnet_model, segments) == ("nonlinear", 1) else f"_{magnet_model}_{segments}seg"
        self.name = layout.system.name + suffix

    @property
    def magnet_names(self):
        return [m.name for m in self.layout.magnets]

    @cached_property
    def stations(self) -> list[Station]:
        out, n = [], self.segments
        for m in self.layout.magnets:
            for j in range(n):
                dx = ((j + 0.5) / n - 0.5) * 1.1 if n > 1 else 0.0
                out.append(Station(f"{m.name}#{j}", m.body, (m.point[0] + dx, m.point[1], m.point[2]), m.rail, m.x + dx))
        for f in self.layout.frames:
            out.append(Station(f"{f.body}#frame", f.body, (0.0, 0.0, 0.0), 0, f.x))
        return out

    def extra_states(self):
        return [f"{m.name}.{s}" for m in self.layout.magnets for s in ("i", "z")]

    def extra_algebraic(self):
        return [f"{st.name}.s" for st in self.stations]

    @cached_property
    def recipe(self) -> ModelRecipe:
        structure = {"kind": "vehicle", "system": self.layout.system.structure(),
                     "magnets": [[m.name, m.body, m.rail] for m in self.layout.magnets],
                     "frames": [f.body for f in self.layout.frames], "magnet_model": self.magnet_model,
                     "segments": self.segments, "track": self.track.describe()}
        # the Jacobian is called about once per 30-100 steps but is ~85% of the C: -O0 for it
        return ModelRecipe(self.name, structure, PACKAGES, self.dae, cold=("jac_dae",))

    def compiled(self, directory=None, rebuild=True, log=print):
        return load(self.recipe, directory, rebuild=rebuild, log=log)

    def extra_parameters(self, defaults: dict | None = None):
        d = defaults or {}
        names = [f"magnet.{n}" for n in MAGNET_PAR] + [f"control.{n}" for n in VOLTAGE_CTRL_PAR] + \
            [f"drive.{n}" for n in DRIVE_PAR]
        return [(n, float(d.get(n, 0.0))) for n in names]

    # -- assembly ----------------------------------------------------------------------------------
    def dae(self) -> DAE:
        n_st = len(self.stations)
        # p of the SX part: the named parameters, gauge and rail height, then T at every station
        form = Formulation(self.layout.system, CasadiBackend(ca.SX), self.extra_states(), self.extra_parameters(),
                           ("rail_and_track", 2 + N_TRACK * n_st), self.extra_algebraic())
        sx = form.dae(self._extension)
        n_named = len(sx.p_names)
        fields = self.track.fields
        t, x, z = ca.MX.sym("t"), ca.MX.sym("x", sx.x.shape[0]), ca.MX.sym("z", sx.z.shape[0])
        p = ca.MX.sym("p", n_named + self.track.size)
        rail = ca.vertcat(p[n_named + fields["gauge"].offset], p[n_named + fields["rail_height"].offset])
        # the track functions take the whole p and index its tail in place (export.expressions)
        s_sym, p_sym = ca.MX.sym("s"), ca.MX.sym("p", p.shape[0])
        e = self.track.expressions(s_sym, p_sym, base=n_named)
        T_expr = ca.vertcat(*[ca.vec(e[k]) for k, _ in TRACK_FIELDS])
        T = ca.Function("track_values", [s_sym, p_sym], [T_expr])
        dT = ca.Function("track_slopes", [s_sym, p_sym], [ca.jacobian(T_expr, s_sym)])
        nz = sx.z.shape[0]
        s_cols = list(range(nz - n_st, nz))
        T_all = ca.vertcat(*[T(z[c], p) for c in s_cols])
        p_sx = ca.vertcat(p[:n_named], rail, T_all)
        names = list(sx.outputs)
        # cse: the kernels' expressions repeat across bodies and magnets; CasADi's SX CSE removes ~20%
        # of the Jacobian's operations
        body = ca.Function("vehicle_sx", [sx.t, sx.x, sx.z, sx.p], [sx.ode, sx.alg] + [sx.outputs[k] for k in names],
                           {"cse": True})
        T_sym = sx.p[n_named + 2:]
        jac = ca.Function("vehicle_sx_jac", [sx.t, sx.x, sx.z, sx.p],
                          [ca.jacobian(e, v) for e in (sx.ode, sx.alg) for v in (sx.t, sx.x, sx.z, T_sym)],
                          {"cse": True})
        res = body(t, x, z, p_sx)
        ode, alg, outs = res[0], res[1], dict(zip(names, res[2:]))
        # d/dz = the SX part's own d/dz plus, through the stations, d/dT dT/ds (one column per station)
        J = dict(zip([f"jac_{o}_{v}" for o in ("ode", "alg") for v in ("t", "x", "z", "T")], jac(t, x, z, p_sx)))
        E = ca.DM(ca.Sparsity.triplet(n_st, nz, list(range(n_st)), s_cols), 1.0)
        dT_all = ca.diagcat(*[dT(z[c], p) for c in s_cols])
        blocks = {f"jac_{o}_{v}": J[f"jac_{o}_{v}"] for o in ("ode", "alg") for v in ("t", "x")}
        for o in ("ode", "alg"):
            blocks[f"jac_{o}_z"] = J[f"jac_{o}_z"] + ca.mtimes([J[f"jac_{o}_T"], dT_all, E])
        meta = dict(sx.meta, magnets=self.magnet_names, stations=[s.name for s in self.stations],
                    segments=self.segments, n_track=N_TRACK, station_columns=s_cols, track_layout=self.track.describe())
        return DAE(t, x, z, p, ode, alg, outs, sx.x_names, sx.z_names, sx.p_names, sx.p_defaults,
                   meta=meta, p_tail=("track", self.track.size), jacobian=blocks)

    def _extension(self, form: Formulation):
        """SX: gaps from the station variables, magnet forces, coil circuits, control, thrust."""
        gauge, height, T_in = form.tail[0], form.tail[1], form.tail[2:]
        mpar = form.named(*[f"magnet.{n}" for n in MAGNET_PAR])
        cpar = form.named(*[f"control.{n}" for n in VOLTAGE_CTRL_PAR])
        speed, s0, kp, kd, mass = (form.named(f"drive.{n}") for n in DRIVE_PAR)
        s_ref = s0 + speed * form.t
        pforce, gap = kernels.point_force("global"), gap_kernel()
        mag, ctrl = magnet_kernel(self.magnet_model), voltage_controller_kernel()
        n = self.segments
        seg_par = ca.vertcat(mpar[0], mpar[1] / n, mpar[2:])  # each segment: 1/n of the pole area
        alg, gaps_at = [], {}
        for k, st in enumerate(self.stations):
            Tk = T_in[k * N_TRACK:(k + 1) * N_TRACK]
            tr, off = {}, 0
            for f, size in TRACK_FIELDS:
                tr[f] = Tk[off:off + size]
                off += size
            irr, dirr = tr["irr"], tr["dirr"]
            rail = ca.vertcat(0, gauge / 2 if st.rail == 0 else -gauge / 2, height) + \
                ca.vertcat(0, irr[2 * st.rail], irr[2 * st.rail + 1])
            drail = ca.vertcat(0, dirr[2 * st.rail], dirr[2 * st.rail + 1])
            out = gap(q=form.q[st.body], v=form.v[st.body], a=form.a[st.body], sm=ca.DM(st.point), r=tr["r"],
                      R=tr["R"], dr=tr["dr"], dR=tr["dR"], rail=rail, drail=drail)
            alg.append(out["rp"][0])                   # x'(s) = 0 defines the station
            gaps_at[st.name] = (form.z_extra[k], out, ca.reshape(tr["R"], 3, 3))
        cols = {key: [] for key in MAGNET_OUTPUTS}
        ode = []
        for k, m in enumerate(self.layout.magnets):
            i, zint = form.x_extra[2 * k], form.x_extra[2 * k + 1]
            gs, rs, accs, lift, guid, ss = [], [], [], 0, 0, []
            for j in range(n):
                st = self.stations[k * n + j]
                s, out, At = gaps_at[st.name]
                c, d = out["rp"][2], out["rp"][1]
                rate = ca.vertcat(out["rate"][2], out["rate"][1])
                f = mag(gap=ca.vertcat(c, d), gap_rate=rate, i=i, v=0, par=seg_par)
                F = ca.mtimes(At, ca.vertcat(0, -f["guidance"], f["lift"]))  # lift closes c; guidance acts along +d
                form.add_force(m.body, pforce(q=form.q[m.body], v=form.v[m.body], par=ca.vertcat(ca.DM(st.point), F))["Q"])
                gs.append(ca.vertcat(c, d))
                rs.append(rate)
                accs.append(ca.dot(At[:, 2], out["acceleration"]))
                lift, guid = lift + f["lift"], guid + f["guidance"]
                ss.append(s)
            gm, rm, acc = sum(gs) / n, sum(rs) / n, sum(accs) / n
            cv = ctrl(c=gm[0], c_dot=rm[0], acc=acc, z=zint, par=cpar)
            circuit = mag(gap=gm, gap_rate=rm, i=i, v=cv["v"], par=mpar)
            ode += [circuit["di_dt"], cv["z_dot"]]
            for key, val in zip(MAGNET_OUTPUTS, (gm[0], gm[1], rm[0], rm[1], i, cv["v"], lift, guid, sum(ss) / n, acc)):
                cols[key].append(val)
        frame_s = []
        for st in self.stations[len(self.layout.magnets) * n:]:
            s, out, At = gaps_at[st.name]
            thrust = mass * (-kp * (s - s_ref - st.x) - kd * (out["s_dot"] - speed))
            form.add_force(st.body, pforce(q=form.q[st.body], v=form.v[st.body],
                                           par=ca.vertcat(0, 0, 0, At[:, 0] * thrust))["Q"])
            frame_s.append(s)
        outputs = {f"magnet_{key}": ca.vertcat(*v) for key, v in cols.items()}
        outputs["frame_station"] = ca.vertcat(*frame_s)
        return {"ode": ode, "alg": alg, "outputs": outputs}

    # -- numeric helpers ---------------------------------------------------------------------------
    def z_guess(self, compiled, s_ref0: float) -> np.ndarray:
        """Algebraic start values: zero accelerations and multipliers, stations at their nominal offsets."""
        z = np.zeros(compiled.nz)
        for c, st in zip(compiled.manifest["meta"]["station_columns"], self.stations):
            z[c] = s_ref0 + st.x
        return z
