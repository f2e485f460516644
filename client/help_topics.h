// `sabodem help TOPIC`: what a user needs beside each command's --help (exit codes, environment,
// the files a run writes, the case file), and the man page's extra sections (help2man includes
// them at build time, client/CMakeLists.txt), so the two never say different things.
#pragma once

#include <string>
#include <vector>

namespace sabodem::cli {

struct HelpTopic {
  const char* name;         // "exit-codes"
  const char* summary;      // one line for the list
  const char* man_section;  // the man page section it becomes ("EXIT STATUS"), or "" for none
  const char* text;
};

const std::vector<HelpTopic>& help_topics();
const HelpTopic* find_help_topic(const std::string& name);

}  // namespace sabodem::cli
