"""Chassis.fmu: the paper's quarter car (eq. 7) without its damper, as a PythonFMU slave.

    m_s a_s = -k_s (x_s - x_u) + f
    m_u a_u = -c_t (v_u - v_i) - k_t (x_u - x_i) + k_s (x_s - x_u) - f
    x_i = road_amplitude sin(2 pi road_frequency t) + x_r,   v_i = its derivative + v_r

Signs as QuarterCar.fmu: displacements from static equilibrium, up positive; the damper force f
(input, positive in compression) acts with +f on the sprung and -f on the unsprung mass; the
damper's input velocity is v_rel = v_u - v_s (output, positive in compression).

Between communication points the inputs are held: f constant (zero-order hold), the road input
x_r(t) = x_r + v_r (t - t_k), v_r constant; the built-in sine road is exact. The chassis is linear
and time invariant in the state z = [x_s, v_s, x_u, v_u, S, C, x_r, v_r, f] with S = sin(w t),
C = cos(w t), so one step is exactly z(t_k + h) = expm(M h) z(t_k) (the matrix is computed once
per step size). The chassis is therefore never the accuracy bottleneck of a co-simulation: all
of the coupling error is the master's.

Outputs that depend on the inputs directly (feedthrough): a_s and a_u depend on f, a_u on x_r and
v_r; the states and v_rel do not. The ModelStructure says so (PythonFMU 0.7 writes no
dependencies and no InitialUnknowns; `to_xml` below adds them).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.default_experiment import DefaultExperiment

# Index of the augmented state.
XS, VS, XU, VU, S, C, XR, VR, F = range(9)

STATES = ("x_s", "v_s", "x_u", "v_u")


class Chassis(Fmi2Slave):
    author = "mr-suspension-fmu tests"
    description = (
        "Quarter car of Wang, Ma, Rakheja, Su (eq. 7) without its damper: damper force f and road in, "
        "relative (damper) velocity v_rel and sprung velocity v_s out; exact (matrix exponential) steps "
        "for a force held over each step"
    )
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=3.0, step_size=1e-4)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # parameters (QuarterCar.fmu's names and defaults)
        self.m_s = 288.9
        self.m_u = 28.6
        self.k_s = 19960.0
        self.k_t = 155900.0
        self.c_t = 100.0
        self.road_amplitude = 0.0
        self.road_frequency = 1.2
        self.x_s_start = 0.0
        self.v_s_start = 0.0
        self.x_u_start = 0.0
        self.v_u_start = 0.0
        # inputs
        self.f = 0.0
        self.x_r = 0.0
        self.v_r = 0.0
        # state
        self.time = 0.0
        self.x_s = 0.0
        self.v_s = 0.0
        self.x_u = 0.0
        self.v_u = 0.0
        self._phi = {}

        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, initial=Fmi2Initial.exact)
        for name, desc in (
            ("m_s", "Sprung mass [kg]"),
            ("m_u", "Unsprung mass [kg]"),
            ("k_s", "Suspension spring stiffness [N/m]"),
            ("k_t", "Tire stiffness [N/m]"),
            ("c_t", "Tire damping [N.s/m]"),
            ("road_amplitude", "Amplitude A of the built-in road x_i = A sin(2 pi f t), added to x_r [m]"),
            ("road_frequency", "Frequency f of the built-in road [Hz]"),
            ("x_s_start", "Sprung-mass displacement at the start [m]"),
            ("v_s_start", "Sprung-mass velocity at the start [m/s]"),
            ("x_u_start", "Unsprung-mass displacement at the start [m]"),
            ("v_u_start", "Unsprung-mass velocity at the start [m/s]"),
        ):
            self.register_variable(Real(name, description=desc, **par))

        inp = dict(causality=Fmi2Causality.input, variability=Fmi2Variability.continuous)
        self.register_variable(Real("f", description="Damper force, positive in compression: +f on the sprung, -f on the unsprung mass [N]", **inp))
        self.register_variable(Real("x_r", description="Road displacement at the tire, added to the built-in sine [m]", **inp))
        self.register_variable(Real("v_r", description="Road velocity at the tire, added to the built-in sine [m/s]", **inp))

        # Outputs: initial = calculated, listed in InitialUnknowns by to_xml below.
        out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.continuous, initial=Fmi2Initial.calculated)
        self.register_variable(Real("v_rel", description="Relative (damper) velocity v_u - v_s, positive in compression [m/s]", getter=lambda: self.v_u - self.v_s, **out))
        for name, desc in (
            ("x_s", "Sprung-mass displacement from static equilibrium, up positive [m]"),
            ("v_s", "Sprung-mass velocity [m/s]"),
            ("x_u", "Unsprung-mass displacement [m]"),
            ("v_u", "Unsprung-mass velocity [m/s]"),
        ):
            self.register_variable(Real(name, description=desc, getter=(lambda n=name: getattr(self, n)), **out))
        self.register_variable(Real("x_rel", description="Suspension deflection x_u - x_s, compression positive [m]", getter=lambda: self.x_u - self.x_s, **out))
        self.register_variable(Real("a_s", description="Sprung-mass acceleration with the force input now set [m/s2]", getter=self._a_s, **out))
        self.register_variable(Real("a_u", description="Unsprung-mass acceleration with the inputs now set [m/s2]", getter=self._a_u, **out))
        self.register_variable(Real("x_road", description="Total road displacement under the tire [m]", getter=lambda: self._road(self.time)[0], **out))

    # ---- model description: dependencies and InitialUnknowns ------------------------

    # Direct feedthrough of each output (names of inputs); the others depend on none.
    FEEDTHROUGH = {"a_s": ("f",), "a_u": ("f", "x_r", "v_r")}
    # Initial values depend on the start-value parameters (and, for feedthrough, the inputs).
    INITIAL_DEPENDS = {
        "v_rel": ("v_s_start", "v_u_start"),
        "x_s": ("x_s_start",),
        "v_s": ("v_s_start",),
        "x_u": ("x_u_start",),
        "v_u": ("v_u_start",),
        "x_rel": ("x_s_start", "x_u_start"),
        "a_s": ("f", "m_s", "k_s", "x_s_start", "x_u_start"),
        "a_u": ("f", "x_r", "v_r", "m_u", "k_s", "k_t", "c_t", "x_s_start", "x_u_start", "v_u_start", "road_amplitude", "road_frequency"),
        "x_road": ("x_r", "road_amplitude", "road_frequency"),
    }

    def to_xml(self, model_options=dict()):
        from xml.etree.ElementTree import SubElement

        root = super().to_xml(model_options)
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        outputs = [v.name for v in self.vars.values() if v.causality == Fmi2Causality.output]
        node = SubElement(structure, "Outputs")
        for name in outputs:
            deps = self.FEEDTHROUGH.get(name, ())
            SubElement(node, "Unknown", self._unknown(index, name, deps))
        node = SubElement(structure, "InitialUnknowns")
        for name in outputs:
            SubElement(node, "Unknown", self._unknown(index, name, self.INITIAL_DEPENDS[name]))
        return root

    @staticmethod
    def _unknown(index, name, deps):
        deps = sorted(index[d] for d in deps)
        attrib = {"index": str(index[name]), "dependencies": " ".join(map(str, deps))}
        if deps:
            attrib["dependenciesKind"] = " ".join(["dependent"] * len(deps))
        return attrib

    # ---- physics -------------------------------------------------------------------------

    def _omega(self):
        return 2.0 * math.pi * self.road_frequency

    def _road(self, t):
        w = self._omega()
        return (self.road_amplitude * math.sin(w * t) + self.x_r, self.road_amplitude * w * math.cos(w * t) + self.v_r)

    def _a_s(self):
        return (-self.k_s * (self.x_s - self.x_u) + self.f) / self.m_s

    def _a_u(self):
        x_i, v_i = self._road(self.time)
        return (-self.c_t * (self.v_u - v_i) - self.k_t * (self.x_u - x_i) + self.k_s * (self.x_s - self.x_u) - self.f) / self.m_u

    def system_matrix(self):
        """M of dz/dt = M z for the augmented state z (see the module docstring)."""
        m_s, m_u, k_s, k_t, c_t = self.m_s, self.m_u, self.k_s, self.k_t, self.c_t
        A, w = self.road_amplitude, self._omega()
        M = np.zeros((9, 9))
        M[XS, VS] = 1.0
        M[VS, XS], M[VS, XU], M[VS, F] = -k_s / m_s, k_s / m_s, 1.0 / m_s
        M[XU, VU] = 1.0
        # m_u a_u = -c_t (v_u - (A w C + v_r)) - k_t (x_u - (A S + x_r)) + k_s (x_s - x_u) - f
        M[VU, XS] = k_s / m_u
        M[VU, XU] = -(k_s + k_t) / m_u
        M[VU, VU] = -c_t / m_u
        M[VU, S] = k_t * A / m_u
        M[VU, C] = c_t * A * w / m_u
        M[VU, XR] = k_t / m_u
        M[VU, VR] = c_t / m_u
        M[VU, F] = -1.0 / m_u
        M[S, C], M[C, S] = w, -w
        M[XR, VR] = 1.0
        return M

    def transition(self, h):
        key = float(h)
        phi = self._phi.get(key)
        if phi is None:
            phi = expm(self.system_matrix() * key)
            if len(self._phi) > 16:
                self._phi.clear()
            self._phi[key] = phi
        return phi

    # ---- FMI -------------------------------------------------------------------------------

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.time = float(start_time)

    def exit_initialization_mode(self):
        self.x_s, self.v_s, self.x_u, self.v_u = self.x_s_start, self.v_s_start, self.x_u_start, self.v_u_start
        self._phi.clear()  # parameters are fixed from here on

    def enter_initialization_mode(self):
        pass

    def do_step(self, current_time, step_size):
        w = self._omega()
        t = float(current_time)
        z = np.array([self.x_s, self.v_s, self.x_u, self.v_u, math.sin(w * t), math.cos(w * t), self.x_r, self.v_r, self.f])
        z = self.transition(step_size) @ z
        self.x_s, self.v_s, self.x_u, self.v_u = (float(z[XS]), float(z[VS]), float(z[XU]), float(z[VU]))
        self.time = t + float(step_size)
        return True

    # FMU states: the whole state (time, masses and inputs), not PythonFMU's default of every
    # variable through its setter (the computed outputs have none).
    def _get_fmu_state(self):
        names = ("time", "x_s", "v_s", "x_u", "v_u", "f", "x_r", "v_r")
        return {name: getattr(self, name) for name in names}

    def _set_fmu_state(self, state):
        for name, value in state.items():
            setattr(self, name, value)
