#include "sabodem/client/help_topics.h"

namespace sabodem::cli {

const std::vector<HelpTopic>& help_topics() {
  static const std::vector<HelpTopic> topics = {
      {"exit-codes", "what sabodem's exit status means, for scripts", "EXIT STATUS",
       "0   success\n"
       "1   other error (a file that cannot be written, an internal error)\n"
       "2   usage: a wrong command line\n"
       "3   invalid case: each problem is printed with its field path\n"
       "4   the job ran and failed (the engine's error is printed)\n"
       "5   the job was cancelled\n"
       "6   the job was interrupted: the server stopped while it ran\n"
       "7   no server answers at the address (or TLS failed)\n"
       "8   no such job or result file\n"
       "9   the server is busy (queue full or a limit): retry later\n"
       "10  unauthenticated: missing or wrong token\n"
       "11  detached: Ctrl-C during watch; the job keeps running\n"
       "12  conflict: the request id names another case's job, or the job is not in a state\n"
       "    for the command (delete while it runs, resume when not INTERRUPTED)\n"
       "13  not serving: `health` reached a server that is starting or stopping\n"},
      {"environment", "variables sabodem reads", "ENVIRONMENT",
       "SABODEM_SERVER    HOST:PORT of a sabodem-server (as --server); unset: an in-process "
       "server\n"
       "SABODEM_TOKEN     the bearer token itself (--token-file takes a file instead)\n"
       "SABODEM_DATA_DIR  the in-process server's job store (as --data-dir); default\n"
       "                  $XDG_DATA_HOME/sabodem or ~/.local/share/sabodem\n"},
      {"results", "the files a run leaves in its results folder", "FILES",
       "loads.csv         t_s and the dam load by every method (Eqs. 20, 21, 23, load cell), one\n"
       "                  row per sample (an ensemble: the members' mean); a hung dam's load\n"
       "                  cell through the logger's low-pass last (output.load_cell_filter_hz)\n"
       "members.csv       the same per ensemble member\n"
       "loads_band.csv    an ensemble's mean and standard deviation per sample\n"
       "summary.json      the figures: front arrival, load at front + N s, peak, plateau, design\n"
       "                  load (Eq. 24) and ratio, trapped and passed boulders, time step, steps,\n"
       "                  the build (SI units; counts are numbers); a figure the run did not\n"
       "                  reach is left out, and \"absent\" says why\n"
       "case.json         the case as submitted, with the build that ran it (provenance); it\n"
       "                  runs again as it is\n"
       "loads.png/.svg    the load chart\n"
       "snapshots.pvd, vtk/  boulder and dam snapshots for ParaView (binary, zlib): boulders\n"
       "                  with diameter (a radius-0.5 sphere glyph scaled by it is true size),\n"
       "                  the dam with member, contact force, axial and bending stress and\n"
       "                  utilisation per element; vtk/flume.vtp the bed and walls. World frame\n"
       "                  (gravity -z) unless output.vtk_frame is BED\n"
       "view.py           after `sabodem view DIR`: paraview --script=DIR/view.py opens it all\n"
       "                  set up (pvbatch DIR/view.py --screenshot out.png for an image)\n"},
      {"cases", "writing a case file", "",
       "A case is proto3 JSON of sabodem.v1.Case (share/sabodem/proto/sabodem/v1/case.proto).\n"
       "Absent fields take the paper's 1/40 flume values; `sabodem schema --markdown` prints "
       "every\n"
       "field's type, unit, default, range and meaning. `sabodem validate CASE` checks a case,\n"
       "names each problem by its field path, prints the time step, steps, memory and design\n"
       "load, and with --output json the case with every default filled in. `sabodem schema`\n"
       "prints the JSON Schema of a case file for editors (every field, its type, range, unit,\n"
       "default and meaning; unknown fields refused). Shipped cases:\n"
       "share/sabodem/cases/ (the paper's flume, its 5-seed ensemble, a small demo).\n"},
  };
  return topics;
}

const HelpTopic* find_help_topic(const std::string& name) {
  for (const HelpTopic& t : help_topics())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace sabodem::cli
