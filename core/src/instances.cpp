// Explicit instantiations of the core templates we ship. This translation unit is built
// with -fno-exceptions -fno-rtti and EIGEN_NO_MALLOC, so a core change that needs any of
// them fails here at build time.
#include "rov/core/allocation.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/nav_attitude_history.hpp"
#include "rov/core/nav_filter.hpp"
#include "rov/core/pid_law.hpp"
#include "rov/core/switched_law.hpp"
#include "rov/core/thrust_curve.hpp"
#include "rov/core/vehicle_model.hpp"

namespace rov::core {

template class MracController<DecoupledModel<double, 1>>;
template class MracController<DecoupledModel<double, 6>>;
template class MracController<DecoupledModel<float, 1>>;
template class MracController<DecoupledModel<float, 6>>;
template class MracController<FossenRegressorModel<double>, AllocationSaturation<double, 8>>;
template class PidLaw<FossenRegressorModel<double>, AllocationSaturation<double, 8>>;
template class SwitchedLaw<FossenRegressorModel<double>, AllocationSaturation<double, 8>>;
template class MracController<FossenRegressorModel<float>, AllocationSaturation<float, 8>>;
template class ThrusterAllocator<double, 8>;
template class ThrusterAllocator<float, 8>;
template class VehicleModel<double>;
template class VehicleModel<float>;
template struct ThrustCurve<double>;
template struct ThrustCurve<float>;
template class NavFilter<double>;
template class NavFilter<float>;
template class NavAttitudeHistory<double, 64>;

}  // namespace rov::core
