// Which build this is: the project's one version (CMakeLists.txt, project()) and the git
// revision it was configured from. Printed by `sabodem --version` and `sabodem-server
// --version`, returned by GetServerInfo, written into every summary.json: design QA needs to
// know which build made a number.
#pragma once

namespace sabodem {

const char* version();       // "0.1.0"
const char* git_revision();  // "a983994" (+ "-dirty" for uncommitted changes), or "unknown"

}  // namespace sabodem
