#pragma once
// Text escaping shared by the XML writers (GraphML, SVG, MJCF).
#include <string>

namespace dgrl {

// Character data or a double- or single-quoted attribute value: & < > " ' become entities, and
// control characters other than tab, newline and carriage return (not allowed in XML 1.0 at all)
// become spaces, so any caller text yields a well-formed document.
std::string xml_escape(const std::string& s);

}  // namespace dgrl
