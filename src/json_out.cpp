// The JSON output of the `unidyn` tool (json_out.hpp).

#include "json_out.hpp"

#include <cmath>
#include <stdexcept>

namespace unidyn::cli {

Json number(double x, const std::string& where) {
  if (!std::isfinite(x))
    throw std::runtime_error("the result " + where + " is not finite (" + std::to_string(x) +
                             "): the state is beyond what double precision evaluates, or the model is singular there");
  return Json(x);
}

void addPlacement(Json& object, const Transform<double>& X, const std::string& key) {
  object["position"] = numbers(X.position(), key + "position");
  object["rotation"] = rows(X.rotationMatrix(), key + "rotation");
}

void writeJson(std::ostream& os, const Json& j, int indent) {
  const auto dump = [](const Json& x) { return x.dump(-1, ' ', false, Json::error_handler_t::replace); };
  const std::string pad(static_cast<size_t>(indent + 2), ' ');
  if (j.is_object() && !j.empty()) {
    os << "{\n";
    size_t k = 0;
    for (const auto& item : j.items()) {
      os << pad << dump(Json(item.key())) << ": ";
      writeJson(os, item.value(), indent + 2);
      os << (++k < j.size() ? ",\n" : "\n");
    }
    os << std::string(static_cast<size_t>(indent), ' ') << "}";
  } else if (j.is_array() && !j.empty() && j[0].is_structured()) {
    os << "[\n";
    for (size_t k = 0; k < j.size(); ++k) {
      os << pad;
      writeJson(os, j[k], indent + 2);
      os << (k + 1 < j.size() ? ",\n" : "\n");
    }
    os << std::string(static_cast<size_t>(indent), ' ') << "]";
  } else if (j.is_array()) {
    os << "[";
    for (size_t k = 0; k < j.size(); ++k) os << (k ? ", " : "") << dump(j[k]);
    os << "]";
  } else {
    os << dump(j);
  }
}

}  // namespace unidyn::cli
