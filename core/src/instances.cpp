// Explicit instantiations of the core templates we ship. This translation unit is built
// with -fno-exceptions -fno-rtti and EIGEN_NO_MALLOC, so a core change that needs any of
// them fails here at build time.
#include "rov/core/decoupled_model.hpp"
#include "rov/core/mrac.hpp"

namespace rov::core {

template class MracController<DecoupledModel<double, 1>>;
template class MracController<DecoupledModel<double, 6>>;
template class MracController<DecoupledModel<float, 1>>;
template class MracController<DecoupledModel<float, 6>>;

}  // namespace rov::core
