/* The C twin of components/compliant_surface.py (see compliant_surface.h). */
#include <math.h>

#include "checks.h"
#include "compliant_surface.h"

static double dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

int compliant_surface_make(CompliantSurface *surface, double stiffness, const double normal[3],
                           const double rest_point[3], double damping) {
    if (checks_unit_vector(3, normal, surface->normal) != 0) return -1;
    surface->stiffness = stiffness;
    surface->damping = damping;
    for (int i = 0; i < 3; i++) surface->rest_point[i] = rest_point[i];
    return 0;
}

Contact compliant_surface_contact(const CompliantSurface *surface, const double x[3],
                                  const double v[3]) {
    Contact contact = {{0.0, 0.0, 0.0}, 0.0, 0.0, 0.0};
    double deformation[3] = {x[0] - surface->rest_point[0], x[1] - surface->rest_point[1],
                             x[2] - surface->rest_point[2]};
    double delta = dot(surface->normal, deformation);
    double delta_dot = dot(surface->normal, v);
    contact.penetration = delta;
    if (delta > 0.0) {
        double magnitude = surface->stiffness * delta + surface->damping * delta_dot;
        if (magnitude > 0.0)
            for (int i = 0; i < 3; i++) contact.force[i] = magnitude * surface->normal[i];
        contact.stored_energy = 0.5 * surface->stiffness * (delta * delta);
    }
    contact.power = dot(contact.force, v);
    return contact;
}
