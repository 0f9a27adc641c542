#include "fleet/sim/avoidance_factory.hpp"

#include <stdexcept>

#include "fleet/control/nh_ttc.hpp"
#include "fleet/control/orca.hpp"
#include "fleet/control/fleet_controller.hpp"

namespace fleet {

std::unique_ptr<CollisionAvoidance> make_avoidance(ControllerKind kind, const WallMap& walls,
                                                   const SafetyFilterParams& params) {
  switch (kind) {
    case ControllerKind::Sbc:
    case ControllerKind::Spgp:
    case ControllerKind::SpgpYield:
      return std::make_unique<SafetyFilter>(walls, params);
    case ControllerKind::Orca:
      return std::make_unique<OrcaAvoidance>(walls, params.barrier.dt);
    case ControllerKind::NhTtc:
      return std::make_unique<NhTtcAvoidance>(walls, params.barrier.dt);
  }
  throw std::invalid_argument(std::string("unknown controller ") + to_string(kind));
}

}  // namespace fleet
