/*
 * Frictionless, elastically compliant plane (Siciliano & Villani 1996): the C twin of
 * components/compliant_surface.py, the same equations in the same order of operations.
 */
#ifndef MCOSIM_COMPLIANT_SURFACE_H
#define MCOSIM_COMPLIANT_SURFACE_H

typedef struct {
    double stiffness, damping;  /* k [N/m], c [N s/m] */
    double normal[3];           /* n, normalised */
    double rest_point[3];       /* x_o [m] */
} CompliantSurface;

typedef struct {
    double force[3];       /* f [N] on the surface */
    double penetration;    /* delta = n . (x - x_o) [m] */
    double power;          /* f . v [W] */
    double stored_energy;  /* k delta^2 / 2 [J] in contact, else 0 */
} Contact;

/* The surface of the parameters; 0, or -1 when |normal| <= CHECKS_NORM_TOLERANCE. */
int compliant_surface_make(CompliantSurface *surface, double stiffness, const double normal[3],
                           const double rest_point[3], double damping);

/* CompliantSurface.contact(x, v): f = n max(0, k delta + c delta_dot) for delta > 0. */
Contact compliant_surface_contact(const CompliantSurface *surface, const double x[3],
                                  const double v[3]);

#endif
