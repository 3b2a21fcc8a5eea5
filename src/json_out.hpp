#pragma once
// The JSON output of the `unidyn` tool (eval, later sim): vectors, matrices as lists of rows, transforms, every
// number finite or an error naming where it is, and a writer that lays a matrix out as rows. Keys stay in the
// order written (nlohmann::ordered_json).

#include <nlohmann/json.hpp>

#include <ostream>
#include <utility>
#include <string>

#include "unidyn/spatial/transform.hpp"

namespace unidyn::cli {

using Json = nlohmann::ordered_json;  // output keys in the order written

/// A finite number; a NaN or infinity (JSON has neither) is an error naming where it is, never written.
Json number(double x, const std::string& where);

/// A vector as an array of numbers; `key` names it in errors (key[k]).
template <typename Derived>
Json numbers(const Eigen::DenseBase<Derived>& v, const std::string& key) {
  Json a = Json::array();
  for (Index k = 0; k < v.size(); ++k) a.push_back(number(double(v[k]), key + "[" + std::to_string(k) + "]"));
  return a;
}

/// A matrix as an array of rows; `key` names it in errors (key[r][c]).
template <typename Derived>
Json rows(const Eigen::DenseBase<Derived>& m, const std::string& key) {
  Json a = Json::array();
  for (Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Index c = 0; c < m.cols(); ++c)
      row.push_back(number(double(m(r, c)), key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]"));
    a.push_back(std::move(row));
  }
  return a;
}

/// A placement X (world from frame, say) as `object`'s keys "position" (3) and "rotation" (3 x 3 rows), named
/// `key` + "position" and `key` + "rotation" in errors.
void addPlacement(Json& object, const Transform<double>& X, const std::string& key);

/// JSON for people as well: objects and arrays of arrays indented, arrays of numbers on one line (a matrix
/// reads as rows). Numbers as nlohmann writes them: the shortest text that reads back as the same double.
void writeJson(std::ostream& os, const Json& j, int indent);

}  // namespace unidyn::cli
