#pragma once
/// Guards of the URDF loader (io/urdf.hpp) against urdfdom 3's and TinyXML's failure modes, checked before urdfdom
/// sees the text, and the capture of urdfdom's console_bridge messages into the loader's errors.

#include <console_bridge/console.h>
#include <tinyxml.h>  // urdfdom 3's XML parser (its CMake target links it)

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace unidyn::urdf {

/// Deepest element nesting accepted (TinyXML recurses once per level; URDFs nest about 5 deep).
constexpr size_t kMaxXmlDepth = 256;

namespace detail {

// An upper bound of the element nesting depth TinyXML reaches parsing `s`: start tags that are not self-closing
// ("<" + letter, '_' or a non-ASCII byte, up to ">" outside quoted values) open a level, end tags close one;
// comments, CDATA and other "<" constructs are skipped the way TinyXML skips them.
inline size_t xmlNestingDepth(const std::string& s) {
  size_t depth = 0, deepest = 0, i = 0;
  const size_t n = s.size();
  const auto skipPast = [&](const char* end, size_t from) {
    const size_t e = s.find(end, from);
    return e == std::string::npos ? n : e + std::char_traits<char>::length(end);
  };
  while ((i = s.find('<', i)) != std::string::npos) {
    const unsigned char c = i + 1 < n ? static_cast<unsigned char>(s[i + 1]) : 0;
    if (s.compare(i, 4, "<!--") == 0) {
      i = skipPast("-->", i + 4);
    } else if (s.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast("]]>", i + 9);
    } else if (c == '/') {
      if (depth > 0) --depth;
      i += 2;
    } else if (std::isalpha(c) || c == '_' || c >= 127) {
      size_t j = i + 1;
      char quote = 0;
      for (; j < n; ++j) {
        if (quote) {
          if (s[j] == quote) quote = 0;
        } else if (s[j] == '"' || s[j] == '\'') {
          quote = s[j];
        } else if (s[j] == '>') {
          break;
        }
      }
      if (!(j < n && s[j - 1] == '/')) deepest = std::max(deepest, ++depth);
      i = j;
    } else {
      i = skipPast(">", i + 1);  // declaration, DOCTYPE, anything else TinyXML reads as "unknown"
    }
  }
  return deepest;
}

// What urdfdom 3 would mishandle in `xml`, as an error message ("" if nothing), checked on TinyXML's parse of it:
// - a cycle of joints (parent link → child link). urdfdom links each link to its children by shared_ptr, so a cycle
//   is a reference cycle: it accepts some (a link its own parent, a cycle the root does not reach) and leaks the
//   parsed model when it rejects the URDF for another reason.
// - '%' in a numeric attribute of a link, joint or material, or in a material name. On a parse error urdfdom passes
//   such text to console_bridge as the printf format ("%n" writes through a garbage pointer). A numeric value with a
//   '%' is invalid anyway.
inline std::string urdfdomPrecheck(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return "";
  static const std::set<std::string> numeric{
      "xyz", "rpy", "value", "size", "radius", "length", "scale", "rgba", "ixx", "ixy", "ixz", "iyy", "iyz", "izz",
      "lower", "upper", "effort", "velocity", "damping", "friction", "soft_lower_limit", "soft_upper_limit",
      "k_position", "k_velocity", "rising", "falling", "multiplier", "offset"};
  for (const TiXmlElement* top = robot->FirstChildElement(); top; top = top->NextSiblingElement()) {
    const std::string kind = top->ValueStr();
    if (kind != "link" && kind != "joint" && kind != "material") continue;
    std::vector<const TiXmlElement*> todo{top};  // depth-first over the subtree (at most kMaxXmlDepth deep)
    while (!todo.empty()) {
      const TiXmlElement* e = todo.back();
      todo.pop_back();
      for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
        const std::string name = a->Name(), value = a->Value();
        if (value.find('%') == std::string::npos) continue;
        if (numeric.count(name) || (e->ValueStr() == "material" && name == "name"))
          return "'%' in attribute '" + name + "' of <" + e->ValueStr() + "> (\"" + value + "\") is not supported";
      }
      for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) todo.push_back(c);
    }
  }
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> children;  // link → (joint, child link)
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* name = j->Attribute("name");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (name && parent && child) children[parent].emplace_back(name, child);
  }
  std::map<std::string, int> state;  // 1: on the depth-first path, 2: done
  for (const auto& start : children) {
    if (state[start.first]) continue;
    state[start.first] = 1;
    std::vector<std::pair<std::string, size_t>> path{{start.first, 0}};
    while (!path.empty()) {
      const std::string link = path.back().first;
      const size_t k = path.back().second++;
      const auto it = children.find(link);
      if (it == children.end() || k >= it->second.size()) {
        state[link] = 2;
        path.pop_back();
        continue;
      }
      const std::string& child = it->second[k].second;
      int& st = state[child];
      if (st == 1) return "joint '" + it->second[k].first + "' closes a cycle (the joints must form a tree)";
      if (st == 0) {
        st = 1;
        path.emplace_back(child, 0);
      }
    }
  }
  return "";
}

// Collects console_bridge messages while alive (urdfdom logs its parse errors there) and restores the
// previous handler afterwards. console_bridge's handler is process-global: do not load from two threads at once.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  CaptureLog() { console_bridge::useOutputHandler(this); }
  ~CaptureLog() override { console_bridge::restorePreviousOutputHandler(); }
  CaptureLog(const CaptureLog&) = delete;
  CaptureLog& operator=(const CaptureLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

}  // namespace detail
}  // namespace unidyn::urdf
