// fulcrum.haptics: the incision force model of [Paper] §4.1.2 eq. (23) and its identification —
// batch least squares with standard errors, and recursive least squares with forgetting; the contact
// laws (Kelvin–Voigt, Hunt–Crossley), the adaptive contact model and the CUSUM change detector.
#include <cmath>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/haptics/change_detector.hpp"
#include "fulcrum/haptics/contact_model.hpp"
#include "fulcrum/haptics/incision_force.hpp"

namespace fulcrum::python {
namespace {

using namespace haptics;  // NOLINT(google-build-using-namespace): binding TU
using Params = IncisionForceParams<double>;
using Model = IncisionForceModel<double>;
using Rls = RecursiveIncisionIdentifier<double>;

std::vector<IncisionSample<double>> samples(const py::handle& r, const py::handle& r_dot, const py::handle& f) {
  const std::vector<double> a = doubles(r, "r"), b = doubles(r_dot, "r_dot"), c = doubles(f, "f");
  if (a.size() != b.size() || a.size() != c.size()) throw py::value_error("r, r_dot, f: expected arrays of one length");
  std::vector<IncisionSample<double>> s(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) s[i] = {a[i], b[i], c[i]};
  return s;
}

}  // namespace

void bindHaptics(py::module_& m) {
  py::class_<Params>(m, "IncisionForceParams", "eq. (23)'s parameters: f = eps (r - r0) + tau r_dot (r - r0) + m g.")
      .def(py::init([](double stiffness, double friction, double weight) { return Params{stiffness, friction, weight}; }),
           py::arg("stiffness") = 0.0, py::arg("friction") = 0.0, py::arg("weight") = 0.0)
      .def_readwrite("stiffness", &Params::stiffness, "epsilon [N/m]")
      .def_readwrite("friction", &Params::friction, "tau [N s/m^2]")
      .def_readwrite("weight", &Params::weight, "m g [N]")
      .def("vector", [](const Params& p) { return array(p.vector()); }, "theta = (eps, tau, m g)")
      .def("__repr__", [](const Params& p) {
        return "IncisionForceParams(stiffness=" + std::to_string(p.stiffness) + ", friction=" + std::to_string(p.friction) +
               ", weight=" + std::to_string(p.weight) + ")";
      });
  m.def("incision_regressor", [](double r, double r_dot, double r0) { return array(incisionRegressor(r, r_dot, r0)); },
        py::arg("r"), py::arg("r_dot"), py::arg("r0"), "phi = (r - r0, r_dot (r - r0), 1): f = phi . theta.");
  py::class_<Model>(m, "IncisionForceModel", "eq. (23): the cutting force after the blade has pierced the surface.")
      .def(py::init<Params, double>(), py::arg("params"), py::arg("r0") = 0.0,
           "InvalidInput for non-finite or negative parameters.")
      .def("force", [](const Model& mo, double r, double r_dot) {
        double f = 0.0;
        check(mo.force(r, r_dot, f), "force");
        return f;
      }, py::arg("r"), py::arg("r_dot"), "f [N] at position r [m] and speed r_dot [m/s].")
      .def("force_many", [](const Model& mo, const py::handle& r, const py::handle& r_dot) {
        const std::vector<double> a = doubles(r, "r"), b = doubles(r_dot, "r_dot");
        if (a.size() != b.size()) throw py::value_error("r, r_dot: expected arrays of one length");
        py::array_t<double> out(static_cast<py::ssize_t>(a.size()));
        for (std::size_t i = 0; i < a.size(); ++i) {
          double f = 0.0;
          check(mo.force(a[i], b[i], f), "force_many");
          out.mutable_at(static_cast<py::ssize_t>(i)) = f;
        }
        return out;
      }, py::arg("r"), py::arg("r_dot"))
      .def_property_readonly("params", &Model::params)
      .def_property_readonly("start", &Model::start, "r0 [m]");

  py::class_<IncisionFit<double>>(m, "IncisionFit", "What batch identification found.")
      .def_readonly("params", &IncisionFit<double>::params)
      .def_readonly("standard_error", &IncisionFit<double>::standard_error)
      .def_readonly("rms_residual", &IncisionFit<double>::rms_residual, "[N]")
      .def_readonly("samples", &IncisionFit<double>::samples);
  m.def("identify_incision_force", [](const py::handle& r, const py::handle& r_dot, const py::handle& f, double r0) {
    return identifyIncisionForce(samples(r, r_dot, f), r0);
  }, py::arg("r"), py::arg("r_dot"), py::arg("f"), py::arg("r0"),
        "Least squares of eq. (23) from recorded samples (column-pivoting QR), with standard errors; "
        "InvalidInput when the data cannot separate the parameters.");

  py::class_<RlsOptions<double>>(m, "RlsOptions", "Forgetting and covariance bounds of the recursive identification.")
      .def(py::init<>())
      .def_readwrite("forgetting", &RlsOptions<double>::forgetting, "lambda in (0, 1]")
      .def_readwrite("initial_covariance", &RlsOptions<double>::initial_covariance)
      .def_readwrite("max_covariance_trace", &RlsOptions<double>::max_covariance_trace)
      .def_readwrite("length_scale", &RlsOptions<double>::length_scale, "[m]")
      .def_readwrite("speed_scale", &RlsOptions<double>::speed_scale, "[m/s]")
      .def_readwrite("adapt", &RlsOptions<double>::adapt, "which of (eps, tau, m g) adapt");
  py::class_<Rls>(m, "RecursiveIncisionIdentifier", "Recursive least squares with forgetting for eq. (23).")
      .def(py::init<Params, double, RlsOptions<double>>(), py::arg("initial"), py::arg("r0"),
           py::arg("options") = RlsOptions<double>{})
      .def("update_status", &Rls::update, py::arg("r"), py::arg("r_dot"), py::arg("f"),
           "One sample; NON_FINITE_INPUT changes nothing.")
      .def("update", [](Rls& rls, double r, double r_dot, double f) { check(rls.update(r, r_dot, f), "update"); },
           py::arg("r"), py::arg("r_dot"), py::arg("f"))
      .def("update_many", [](Rls& rls, const py::handle& r, const py::handle& r_dot, const py::handle& f) {
        for (const IncisionSample<double>& s : samples(r, r_dot, f)) check(rls.update(s.r, s.r_dot, s.f), "update_many");
      }, py::arg("r"), py::arg("r_dot"), py::arg("f"), "Every sample in order (stops at the first refused one).")
      .def_property_readonly("params", &Rls::params)
      .def_property_readonly("uncertainty", &Rls::uncertainty)
      .def_property_readonly("covariance", [](const Rls& rls) { return array2(rls.covariance()); })
      .def_property_readonly("samples", &Rls::samples);

  py::enum_<ContactLaw>(m, "ContactLaw", "The contact law along the normal.")
      .value("KELVIN_VOIGT", ContactLaw::kKelvinVoigt)
      .value("HUNT_CROSSLEY", ContactLaw::kHuntCrossley);
  py::class_<ContactParams>(m, "ContactParams",
                            "A contact law: f = k d0 (d/d0)^n + c d_dot (Kelvin-Voigt) or k d0 (d/d0)^n (1 + lambda d_dot) "
                            "(Hunt-Crossley), d = x - surface the penetration.")
      .def(py::init<>())
      .def_readwrite("law", &ContactParams::law)
      .def_readwrite("stiffness", &ContactParams::stiffness, "k, the secant stiffness at reference_depth [N/m]")
      .def_readwrite("damping", &ContactParams::damping, "c [N s/m] (Kelvin-Voigt) or lambda [s/m] (Hunt-Crossley)")
      .def_readwrite("exponent", &ContactParams::exponent, "n >= 1")
      .def_readwrite("reference_depth", &ContactParams::reference_depth, "d0 [m]")
      .def_readwrite("surface", &ContactParams::surface, "s [m]: contact for x > s");
  m.def("validate_contact", [](const ContactParams& p) { return validate(p); }, py::arg("params"),
        "OK, NON_FINITE_INPUT or INVALID_ARGUMENT.");
  m.def("contact_force", [](const ContactParams& p, double x, double v) {
    double f = 0.0;
    check(contactForce(p, x, v, f), "contact_force");
    return f;
  }, py::arg("params"), py::arg("x"), py::arg("v"), "The law's force [N] (>= 0) at position x [m], rate v [m/s].");
  using Adapt = ContactAdaptationOptions;
  py::class_<Adapt>(m, "ContactAdaptationOptions", "How an AdaptiveContactModel learns (see docs/haptics.md).")
      .def(py::init<>())
      .def_readwrite("forgetting", &Adapt::forgetting)
      .def_readwrite("force_noise", &Adapt::force_noise, "[N]")
      .def_readwrite("model_tolerance", &Adapt::model_tolerance)
      .def_readwrite("contact_force", &Adapt::contact_force, "[N]")
      .def_readwrite("min_depth", &Adapt::min_depth, "[m]")
      .def_readwrite("stiffness_sd", &Adapt::stiffness_sd, "of ln k")
      .def_readwrite("damping_sd", &Adapt::damping_sd)
      .def_readwrite("surface_sd", &Adapt::surface_sd, "[m]")
      .def_readwrite("exponent_sd", &Adapt::exponent_sd)
      .def_readwrite("max_exponent", &Adapt::max_exponent)
      .def_readwrite("relocate", &Adapt::relocate)
      .def_readwrite("confirm_contact", &Adapt::confirm_contact)
      .def_readwrite("rise_cycles", &Adapt::rise_cycles)
      .def_readwrite("detect_changes", &Adapt::detect_changes)
      .def_readwrite("change_drift", &Adapt::change_drift)
      .def_readwrite("change_threshold", &Adapt::change_threshold)
      .def_readwrite("change_warmup", &Adapt::change_warmup)
      .def_readwrite("rebase_min_depth", &Adapt::rebase_min_depth, "[m]");
  py::enum_<ContactUpdate>(m, "ContactUpdate", "What a report changed.")
      .value("NONE", ContactUpdate::kNone)
      .value("ADAPTED", ContactUpdate::kAdapted)
      .value("RELOCATED", ContactUpdate::kRelocated)
      .value("REBASED", ContactUpdate::kRebased);
  py::class_<AdaptiveContactModel>(m, "AdaptiveContactModel",
                                   "A contact law whose stiffness, damping, exponent and surface follow the slave's reports.")
      .def(py::init<const ContactParams&, const Adapt&>(), py::arg("prior"), py::arg("options") = Adapt{},
           "InvalidInput naming an invalid field.")
      .def("predict", [](AdaptiveContactModel& a, double x, double v) {
        AdaptiveContactModel::Force f = AdaptiveContactModel::Force::Zero();
        check(a.predict(ContactCommand{x, v}, f), "predict");
        return f(0);
      }, py::arg("x"), py::arg("v"), "One rendering cycle: the force [N] for the command (advances the rendered law).")
      .def("force", [](const AdaptiveContactModel& a, double x, double v) {
        double f = 0.0;
        check(a.force(ContactCommand{x, v}, f), "force");
        return f;
      }, py::arg("x"), py::arg("v"), "The rendered law's force [N], without advancing it.")
      .def("report", [](AdaptiveContactModel& a, double x, double v, double measured) {
        ContactUpdate what = ContactUpdate::kNone;
        const Status s = a.report(ContactCommand{x, v}, measured, what);
        if (s != Status::kOk && s != Status::kThresholdReached) check(s, "report");
        return what;
      }, py::arg("x"), py::arg("v"), py::arg("measured"), "One slave report (position, rate, measured force [N]).")
      .def_property_readonly("params", &AdaptiveContactModel::params, "the estimate")
      .def_property_readonly("rendered", &AdaptiveContactModel::rendered, "what predict renders")
      .def_property_readonly("confirmed", &AdaptiveContactModel::confirmed)
      .def_property_readonly("residual", &AdaptiveContactModel::residual)
      .def_property_readonly("adaptations", &AdaptiveContactModel::adaptations)
      .def_property_readonly("relocations", &AdaptiveContactModel::relocations)
      .def_property_readonly("changes", &AdaptiveContactModel::changes);
  py::class_<CusumOptions>(m, "CusumOptions", "Drift and threshold of a CusumDetector, in normalised residuals.")
      .def(py::init<>())
      .def_readwrite("drift", &CusumOptions::drift)
      .def_readwrite("threshold", &CusumOptions::threshold);
  py::class_<CusumDetector> cusum(m, "CusumDetector", "Two-sided CUSUM on a normalised residual.");
  py::enum_<CusumDetector::Change>(cusum, "Change")
      .value("NONE", CusumDetector::Change::kNone)
      .value("UP", CusumDetector::Change::kUp)
      .value("DOWN", CusumDetector::Change::kDown);
  cusum.def(py::init([](const CusumOptions& o) {
         if (!(o.drift > 0.0) || !std::isfinite(o.drift)) throw InvalidInput("CusumOptions.drift", "must be finite and > 0");
         if (!(o.threshold > 0.0) || !std::isfinite(o.threshold))
           throw InvalidInput("CusumOptions.threshold", "must be finite and > 0");
         return CusumDetector(o);
       }), py::arg("options") = CusumOptions{})
      .def("update", &CusumDetector::update, py::arg("z"), "One residual; the change it detected (the sums restart).")
      .def("reset", &CusumDetector::reset)
      .def_property_readonly("high", &CusumDetector::high)
      .def_property_readonly("low", &CusumDetector::low);
}

}  // namespace fulcrum::python
