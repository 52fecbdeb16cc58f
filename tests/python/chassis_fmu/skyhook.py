"""Skyhook.fmu: QuarterCar.fmu's eq. 8 as a tiny PythonFMU controller for the FMU container.

    i = min(k_sky |v_s|, i_max)  while  v_s (v_s - v_u) >= 0, i.e. v_s v_rel <= 0,  else 0

The current is a direct-feedthrough function of the inputs v_s and v_rel (v_rel = v_u - v_s,
positive in compression); the FMU has no state.
"""

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class Skyhook(Fmi2Slave):
    author = "mr-suspension-fmu tests"
    description = "Skyhook on-off current law (eq. 8 of Wang, Ma, Rakheja, Su) as QuarterCar.fmu implements it"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k_sky = 7.0
        self.i_max = 1.0
        self.v_s = 0.0
        self.v_rel = 0.0
        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, initial=Fmi2Initial.exact)
        self.register_variable(Real("k_sky", description="Skyhook gain [A.s/m]", **par))
        self.register_variable(Real("i_max", description="Current limit [A]", **par))
        inp = dict(causality=Fmi2Causality.input, variability=Fmi2Variability.continuous)
        self.register_variable(Real("v_s", description="Sprung-mass velocity [m/s]", **inp))
        self.register_variable(Real("v_rel", description="Relative velocity v_u - v_s, compression positive [m/s]", **inp))
        self.register_variable(Real("i", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    initial=Fmi2Initial.calculated, description="Coil current [A]", getter=self.current))

    def current(self):
        return min(self.k_sky * abs(self.v_s), self.i_max) if -self.v_s * self.v_rel >= 0.0 else 0.0

    def to_xml(self, model_options=dict()):
        from xml.etree.ElementTree import SubElement

        root = super().to_xml(model_options)
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        deps = f"{index['v_s']} {index['v_rel']}"
        for section, extra in (("Outputs", ()), ("InitialUnknowns", ("k_sky", "i_max"))):
            d = " ".join(sorted([str(index["v_s"]), str(index["v_rel"])] + [str(index[e]) for e in extra], key=int))
            node = SubElement(structure, section)
            SubElement(node, "Unknown", {"index": str(index["i"]), "dependencies": d,
                                         "dependenciesKind": " ".join(["dependent"] * len(d.split()))})
        return root

    def do_step(self, current_time, step_size):
        return True
