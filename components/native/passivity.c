/* The C twin of components/passivity.py's two-port PO/PC (see passivity.h). */
#include <math.h>

#include "passivity.h"

/* _can_act: a PC acting on the squared variable q has a finite gain for the deficit. */
static int can_act(double q, double deficit, double dT) {
    double scale = dT * q;
    return q > 0.0 && scale > 0.0 && isfinite(2.0 * deficit / scale);
}

/* pc_gain: alpha = deficit / (dT v^2) (q = v^2, the paper's case 2 and 3 law), or beta
 * = deficit / (dT f^2) (q = f^2); 0 when the PC cannot act (the deficit is carried). */
static double pc_gain(double deficit, double dT, double q) {
    if (!(deficit > 0.0 && can_act(q, deficit, dT))) return 0.0;
    return deficit / (dT * q);
}

/* Python's max(0.0, x): x only if it is greater (not NaN, not -0.0). */
static double max_zero(double x) { return x > 0.0 ? x : 0.0; }

void two_port_passivity_make(TwoPortPassivity *two_port, double dT, double E0,
                             int series_left, int series_right) {
    two_port->dT = dT;
    two_port->series_left = series_left;
    two_port->series_right = series_right;
    two_port->books = (PassivityBooks){E0, E0, 0.0, 0.0};
}

typedef struct {
    double case_number, gain_left, gain_right;
} Action;

/* _Bookkeeper.advance: the case analysis of eqs. (3)-(4) on the energies p = dT f v into
 * the network at each port; q is each PC's squared acting variable. The PCs dissipate
 * exactly the deficit -E, shared as the module docstring of components/passivity.py
 * says (case 4.1 nets the right port's generation with E_prev, the energy after the
 * previous sample's PCs); a port whose PC cannot act passes its share to the other, or
 * the deficit is carried over. */
static Action advance(PassivityBooks *books, double dT, double p_left, double p_right,
                      double q_left, double q_right) {
    double previous = books->after;
    double energy = previous + p_left + p_right;
    books->observed += p_left + p_right;
    if (energy >= 0.0) {
        books->after = energy;
        return (Action){1.0, 0.0, 0.0};
    }
    double deficit = -energy, d_left = 0.0, d_right = 0.0, case_number;
    if (p_left < 0.0 && 0.0 <= p_right) {
        case_number = 2.0, d_left = deficit;
    } else if (p_right < 0.0 && 0.0 <= p_left) {
        case_number = 3.0, d_right = deficit;
    } else if (p_left < 0.0 && p_right < 0.0) {
        double net_right = previous + p_right;
        if (net_right < 0.0) {
            /* -(E + d_right) = -p_left up to rounding; written so that E_after is 0. */
            case_number = 4.1, d_right = -net_right;
            d_left = max_zero(-(energy + d_right));
        } else {
            case_number = 4.2, d_left = deficit;
        }
    } else {
        case_number = 0.0, d_left = deficit;  /* "carry" */
    }
    int can_left = can_act(q_left, deficit, dT), can_right = can_act(q_right, deficit, dT);
    if (!can_left) d_right = d_right + d_left, d_left = 0.0;
    if (!can_right) d_left = can_left ? d_left + d_right : 0.0, d_right = 0.0;
    Action action = {case_number, pc_gain(d_left, dT, q_left), pc_gain(d_right, dT, q_right)};
    books->after = (energy + d_right) + d_left;
    books->dissipated_left += d_left;
    books->dissipated_right += d_right;
    return action;
}

TwoPortSample two_port_passivity_step(TwoPortPassivity *two_port, double v_left,
                                      double v_right, double f_left_in, double f_right_in) {
    /* the right port in the "load" convention: power in = -f v (Python: sign = -1) */
    double power_left = f_left_in * v_left, power_right = -f_right_in * v_right;
    double q_left = two_port->series_left ? v_left * v_left : f_left_in * f_left_in;
    double q_right = two_port->series_right ? v_right * v_right : f_right_in * f_right_in;
    PassivityBooks *books = &two_port->books;
    Action action = advance(books, two_port->dT, two_port->dT * power_left,
                            two_port->dT * power_right, q_left, q_right);
    TwoPortSample sample = {f_left_in, f_right_in, 0.0, 0.0, books->observed, books->after,
                            books->dissipated_left, books->dissipated_right,
                            action.case_number};
    if (two_port->series_left) {  /* series PC: f = f_in + alpha v */
        sample.alpha_left = action.gain_left;
        sample.f_left = f_left_in + action.gain_left * v_left;
    }
    if (two_port->series_right) {  /* "load": f = f_in - alpha v, a damper on the load */
        sample.alpha_right = action.gain_right;
        sample.f_right = f_right_in - action.gain_right * v_right;
    }
    return sample;
}
