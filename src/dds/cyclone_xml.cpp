#include <cctype>

#include "dds/participant.hpp"

namespace rangesift::dds {

namespace {

std::string xml_attr(std::string_view s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

// "192.168.1.2", "fe80::1": an address; anything else ("lo", "eth0", "wlan0") is an interface name.
bool is_address(std::string_view s) {
  bool digit = false;
  for (char ch : s) {
    if (ch == ':') return true;
    if (std::isdigit(static_cast<unsigned char>(ch)) != 0) {
      digit = true;
    } else if (ch != '.') {
      return false;
    }
  }
  return digit;
}

}  // namespace

std::string cyclone_xml(const config::DdsSection& s) {
  if (!s.xml.empty()) return s.xml;
  if (s.interfaces.empty()) return {};
  std::string x = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  for (const auto& i : s.interfaces) {
    x += is_address(i) ? "<NetworkInterface address=\"" : "<NetworkInterface name=\"";
    x += xml_attr(i) + "\"/>";
  }
  x += "</Interfaces></General></Domain></CycloneDDS>";
  return x;
}

}  // namespace rangesift::dds
