#include "encode.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace funnelras::codec::internal {

void ThrowNonFinite(const char* what) {
  throw std::logic_error(std::string("codec: refusing to encode a non-finite ") + what);
}

nlohmann::json EncodeVector(const Vector& vector, const char* what) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index k = 0; k < vector.size(); ++k) out.push_back(Finite(vector[k], what));
  return out;
}

}  // namespace funnelras::codec::internal
