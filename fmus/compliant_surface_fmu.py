"""FMU ``CompliantSurface``: unilateral compliant plane ``f = k n n^T (x - x_o)``.

Ports map one to one onto :class:`components.compliant_surface.CompliantSurface`
(Siciliano & Villani 1996, environment model); see that class for the equations and the
sign convention (``f`` is the force the contact point exerts on the surface).
"""
from components.compliant_surface import CompliantSurface as SurfaceModel
from fmus.block import vector_names, writer
from fmus.slave import CosimSlave

#: Every output, in the order :meth:`CompliantSurface.compute_outputs` writes them.
WRITE_OUTPUTS = writer(vector_names("f", 3) + ("penetration", "in_contact", "power",
                                                 "stored_energy"))


class CompliantSurface(CosimSlave):
    """Frictionless compliant plane with optional normal damping and loss of contact."""

    description = ("Unilateral compliant plane: contact force f = k n n^T (x - x_o) (+ normal "
                   "damping) while the point penetrates, exactly zero otherwise")
    memoryless = True  # outputs from the inputs and parameters alone

    def declare_ports(self):
        self.parameter("k", 1.0e5, "N/m", "Surface stiffness k", minimum=0.0)
        self.vector_parameter("n", [1.0, 0.0, 0.0], "1",
                              "Outward surface normal n (normalised; must not be zero)")
        self.vector_parameter("x_o", [1.0, 0.0, 0.0], "m", "A point x_o of the undeformed plane")
        self.parameter("damping", 0.0, "N.s/m", "Normal damping c (force clipped at zero)",
                       minimum=0.0)
        self.vector_input("x", [0.0, 0.0, 0.0], "m", "Contact point position x")
        self.vector_input("v", [0.0, 0.0, 0.0], "m/s", "Contact point velocity v")
        self.vector_output("f", 3, "N", "Contact force f exerted on the surface",
                           depends_on=("x", "v"))
        self.output("penetration", "m", "Penetration n . (x - x_o); positive in contact",
                    depends_on=("x",))
        self.output("in_contact", "1", "1 while penetrating, 0 otherwise", depends_on=("x",))
        self.output("power", "W", "Power f . v delivered into the surface",
                    depends_on=("x", "v"))
        self.output("stored_energy", "J", "Elastic energy 0.5 k penetration^2",
                    depends_on=("x",))
        self.model = None

    def build_component(self):
        self.model = SurfaceModel(self.v["k"], self.vector("n", 3), self.vector("x_o", 3),
                                  self.v["damping"])

    def compute_outputs(self):
        # The component takes the elements as they are (it makes its own arrays).
        elements = self.finite_vector_elements(("x", "v"), 3)
        force, penetration, power, energy = self.model.contact(elements[:3], elements[3:])
        WRITE_OUTPUTS(self.v, (*force.tolist(), penetration,
                               1.0 if penetration > 0.0 else 0.0, power, energy))
