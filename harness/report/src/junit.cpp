#include "hil/report/junit.hpp"

#include <sstream>

#include "hil/report/file_io.hpp"
#include "hil/report/plot.hpp"

namespace hil::harness {

size_t JunitSuite::failures() const {
  size_t n = 0;
  for (const auto& c : cases) n += c.failure ? 1 : 0;
  return n;
}

std::string junit_xml(const JunitSuite& suite) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"" << xml_escape(suite.name) << "\" tests=\""
      << suite.cases.size() << "\" failures=\"" << suite.failures() << "\">\n";
  for (const auto& c : suite.cases) {
    xml << "  <testcase classname=\"" << xml_escape(c.classname) << "\" name=\"" << xml_escape(c.name) << "\">";
    if (c.failure) xml << "<failure message=\"" << xml_escape(*c.failure) << "\"/>";
    xml << "</testcase>\n";
  }
  xml << "</testsuite>\n";
  return xml.str();
}

void write_junit(const std::filesystem::path& file, const JunitSuite& suite) {
  write_file_atomically(file, junit_xml(suite));
}

}  // namespace hil::harness
