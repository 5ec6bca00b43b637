// The design library (core/include/snapff/design.h), wrapped: arrays in, arrays out. The
// plant's blocks (nb, 8) and the controller's sections (ns, 5) are read in place: their
// rows are the core's structs.
#include <cmath>
#include <string>
#include <vector>

#include "common.h"
extern "C" {
#include "snapff/design.h"
}

namespace snapff_binding {
namespace {

static_assert(sizeof(sf_plant_block) == 8 * sizeof(double), "a block is one row of 8");
static_assert(sizeof(sf_sos_section) == 5 * sizeof(double), "a section is one row of 5");
static_assert(sizeof(sf_complex) == 2 * sizeof(double), "a complex is re, im");

using Rows = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

const sf_plant_block *blocks_of(const Rows &b) {
    if (b.shape(1) != 8 || b.shape(0) < 1) throw nb::value_error("blocks must be (nb >= 1, 8)");
    return reinterpret_cast<const sf_plant_block *>(b.data());
}

const sf_sos_section *sections_of(const Rows &s) {
    if (s.shape(1) != 5 || s.shape(0) < 1) throw nb::value_error("sos must be (ns >= 1, 5)");
    return reinterpret_cast<const sf_sos_section *>(s.data());
}

sf_loop_model loop_of(const Rows &blocks, const Rows &sos, unsigned delay, double ts) {
    return sf_loop_model{blocks_of(blocks), blocks.shape(0), sections_of(sos), sos.shape(0), delay, ts};
}

// out: the complex responses as interleaved re, im (a complex128 array viewed as float64).
void check_out(const In1 &f, const Out1 &out) {
    if (out.shape(0) != 2 * f.shape(0)) throw nb::value_error("out must hold 2 doubles per frequency");
}

}  // namespace

void add_design(nb::module_ &m) {
    m.attr("MARGIN_GRID") = SF_MARGIN_GRID;
    // the responses at each frequency of f, on the rows the core reads in place
    auto frf = [](auto respond) {
        return [respond](Rows rows, In1 f, double ts, Out1 out) {
            check_out(f, out);
            sf_complex *h = reinterpret_cast<sf_complex *>(out.data());
            const auto of = respond(rows);
            nb::gil_scoped_release nogil;
            for (size_t i = 0; i < f.shape(0); ++i) h[i] = of(f.data()[i], ts);
        };
    };
    m.def("plant_frf", frf([](const Rows &b) {
              return [p = blocks_of(b), n = b.shape(0)](double fi, double ts) { return sf_plant_frf(p, n, fi, ts); };
          }),
          nb::arg("blocks"), nb::arg("f"), nb::arg("ts"), nb::arg("out"), "P at f [Hz] into out (sf_plant_frf).");
    m.def("sos_frf", frf([](const Rows &s) {
              return [p = sections_of(s), n = s.shape(0)](double fi, double ts) { return sf_sos_frf(p, n, fi, ts); };
          }),
          nb::arg("sos"), nb::arg("f"), nb::arg("ts"), nb::arg("out"), "C at f [Hz] into out (sf_sos_frf).");
    m.def(
        "block_frfs",
        [](Rows blocks, In1 f, double ts, Out2 out) {
            const sf_plant_block *b = blocks_of(blocks);
            const size_t nb_ = blocks.shape(0), n = f.shape(0);
            if (out.shape(0) != nb_ || out.shape(1) != 2 * n)
                throw nb::value_error("out must be (n_blocks, 2 doubles per frequency)");
            sf_complex *h = reinterpret_cast<sf_complex *>(out.data());
            nb::gil_scoped_release nogil;
            for (size_t i = 0; i < n; ++i) {   // z - 1 once per frequency
                const sf_complex zm1 = sf_zm1(f.data()[i], ts);
                for (size_t k = 0; k < nb_; ++k) h[k * n + i] = sf_plant_frf_zm1(b + k, 1, zm1);
            }
        },
        nb::arg("blocks"), nb::arg("f"), nb::arg("ts"), nb::arg("out"),
        "Each block's own response at f [Hz] (sf_plant_frf of one block), row by row.");
    m.def(
        "design_pd",
        [](Rows blocks, double ts, double crossover_hz, double lead_ratio, double lowpass_hz,
           double lowpass_damping, unsigned delay, double integrator_hz) {
            const sf_pd_params p{crossover_hz, lead_ratio, lowpass_hz, lowpass_damping, integrator_hz};
            sf_sos_section s[SF_PD_MAX_SECTIONS];
            size_t ns = 0;
            double gain = 0;
            check(sf_design_pd(&p, blocks_of(blocks), blocks.shape(0), delay, ts, s, &ns, &gain), "pd design");
            nb::list rows;
            for (size_t i = 0; i < ns; ++i) rows.append(nb::make_tuple(s[i].b0, s[i].b1, s[i].b2, s[i].a1, s[i].a2));
            return nb::make_tuple(rows, gain);
        },
        nb::arg("blocks"), nb::arg("ts"), nb::arg("crossover_hz"), nb::arg("lead_ratio"),
        nb::arg("lowpass_hz"), nb::arg("lowpass_damping"), nb::arg("delay"), nb::arg("integrator_hz") = 0.0,
        "The PD's (PID's) sections (b0 b1 b2 a1 a2) and its gain [N/m] (sf_design_pd).");
    m.def(
        "loop_margins",
        [](Rows blocks, Rows sos, unsigned delay, double ts) {
            const sf_loop_model lm = loop_of(blocks, sos, delay, ts);
            const size_t len = sf_design_work_len(&lm);
            if (len == 0) throw nb::value_error("the loop is too large");
            std::vector<double> work(len);
            sf_margins g;
            sf_status st;
            {
                nb::gil_scoped_release nogil;
                st = sf_design_margins(&lm, work.data(), len, &g);
            }
            check(st, "loop margins");
            nb::dict d;
            d["crossover_hz"] = g.crossover_hz;
            d["sensitivity_peak_db"] = g.sensitivity_peak_db;
            d["sensitivity_peak_hz"] = g.sensitivity_peak_hz;
            d["modulus_margin"] = g.modulus_margin;
            d["gain_margin_db"] = g.gain_margin_db;
            d["gain_margin_hz"] = g.gain_margin_hz;
            d["phase_margin_deg"] = g.phase_margin_deg;
            d["phase_margin_hz"] = g.phase_margin_hz;
            d["stable"] = g.stable != 0;
            d["spectral_radius"] = g.spectral_radius;
            return d;
        },
        nb::arg("blocks"), nb::arg("sos"), nb::arg("delay"), nb::arg("ts"),
        "Margins and stability of L = C P z^-delay (sf_design_margins), as a dict.");
    m.def(
        "loop_poles",
        [](Rows blocks, Rows sos, unsigned delay, double ts, Out1 out) {
            const sf_loop_model lm = loop_of(blocks, sos, delay, ts);
            const size_t n = sf_design_order(&lm), len = sf_design_work_len(&lm);
            if (len == 0) throw nb::value_error("the loop is too large");
            if (out.shape(0) != 2 * n) throw nb::value_error("out must hold 2 doubles per pole");
            std::vector<double> work(len), re(n), im(n);
            sf_status st;
            {
                nb::gil_scoped_release nogil;
                st = sf_design_poles(&lm, work.data(), len, re.data(), im.data());
            }
            check(st, "closed-loop poles");
            for (size_t i = 0; i < n; ++i) {
                out.data()[2 * i] = re[i];
                out.data()[2 * i + 1] = im[i];
            }
        },
        nb::arg("blocks"), nb::arg("sos"), nb::arg("delay"), nb::arg("ts"), nb::arg("out"),
        "The closed-loop poles (sf_design_poles) into out, interleaved re, im.");
    m.def(
        "snap_gain",
        [](double mass, In1 freq_hz, In1 gain) {
            if (freq_hz.shape(0) != gain.shape(0)) throw nb::value_error("freq_hz and gain differ in length");
            double delta = 0;
            check(sf_design_snap_gain(mass, freq_hz.shape(0), freq_hz.data(), gain.data(), &delta), "eq. 10");
            return delta;
        },
        nb::arg("mass"), nb::arg("freq_hz"), nb::arg("gain"), "Eq. 10 on a modal model (sf_design_snap_gain).");
    m.def("peak_abs", [](In1 x) { return sf_peak_abs(x.data(), x.shape(0)); }, nb::arg("x"));
    m.def(
        "rms",
        [](In1 x) {
            if (x.shape(0) == 0) throw nb::value_error("rms of no samples");
            return sf_rms(x.data(), x.shape(0));
        },
        nb::arg("x"));
    m.def(
        "settling_index",
        [](In1 e, size_t start, size_t stop, double band) {
            if (stop > e.shape(0)) throw nb::value_error("stop beyond the signal");
            return sf_settling_index(e.data(), start, stop, band);
        },
        nb::arg("e"), nb::arg("start"), nb::arg("stop"), nb::arg("band"),
        "First sample of the window from which |e| <= band to its end; -1: not settled.");
    m.def(
        "advance_errors",
        [](In1 r, size_t advance, Out1 e) {
            if (e.shape(0) != r.shape(0)) throw nb::value_error("e must have the length of r");
            sf_advance_errors(r.data(), r.shape(0), advance, e.data());
        },
        nb::arg("r"), nb::arg("advance"), nb::arg("e"));
}

}  // namespace snapff_binding
