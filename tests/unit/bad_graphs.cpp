#include "bad_graphs.hpp"

namespace dsr::test {

const std::vector<BadGraphCase>& BadGraphCases() {
  static const std::vector<BadGraphCase> cases = {
      {"UnknownKeyword", "agents 3\nsource 3\nnode 1 2\n", 3, "unknown keyword 'node'"},
      {"BadNumber", "agents 3\nsource 3\nedge 1 2 heavy\n", 3, "bad number 'heavy'"},
      {"BadAgentId", "agents 3\nsource 3\nedge 1 two\n", 3, "bad agent id 'two'"},
      {"AgentOutOfRange", "agents 3\nsource 3\n\nedge 1 4\n", 4, "agent 4 out of range 1..3"},
      {"SourceOutOfRange", "agents 3\nsource 0\n", 2, "agent 0 out of range 1..3"},
      {"SelfLoop", "agents 3\nsource 3\nedge 2 2\n", 3, "self loop on agent 2"},
      {"ZeroWeight", "agents 3\nsource 3\nedge 1 2 0\n", 3, "non-positive weight 0"},
      {"NegativeWeight", "agents 3\nsource 3\nlink 1 2 -1.5\n", 3, "non-positive weight -1.5"},
      {"NegativeSourceWeight", "agents 3\nsource 3 -2\n", 2, "non-positive weight -2"},
      {"DuplicateEdge", "agents 3\nsource 3\nedge 1 2\nedge 1 2 3\n", 4,
       "duplicate edge: agent 1 already listens to agent 2"},
      {"EdgeThenLink", "agents 3\nsource 3\nedge 2 1\n# covers 2 <- 1 again\nlink 1 2\n", 5,
       "duplicate edge: agent 2 already listens to agent 1"},
      {"DuplicateSource", "agents 3\nsource 3\nsource 3 2\n", 3, "duplicate source link to agent 3"},
      {"DuplicateInitial", "agents 3\nsource 3\ninitial 1 0.5\ninitial 1 0.25\n", 4,
       "duplicate initial state for agent 1"},
      {"NoSourceLink", "agents 3\nlink 1 2\nlink 2 3\n", 3,
       "no source link: at least one 'source I' is needed"},
      {"Unreachable", "agents 4\nsource 1\nedge 2 1\nlink 3 4\n", 0,
       "no directed path from the source to agents 3 4 (Assumption 1)"},
      {"UnreachableOne", "agents 3\nsource 1\nedge 2 1\nedge 2 3\n", 0,
       "no directed path from the source to agent 3 (Assumption 1)"},
      {"AgentsNotFirst", "# a comment first is fine\nsource 1\nagents 3\n", 2,
       "'agents N' must come first"},
      {"AgentsTwice", "agents 3\nagents 4\n", 2, "'agents' given twice"},
      {"AgentCountNotWhole", "agents 2.5\n", 1,
       "agent count must be a whole number in 2..100000, got 2.5"},
      {"EdgeWordCount", "agents 3\nsource 3\nedge 1\n", 3, "expected 'edge I J [W]'"},
      {"NoAgentsLine", "# nothing\n\n", 2, "no 'agents N' line"},
      // Found by fuzz/graph_file_fuzz: an empty file was named as line 0.
      {"EmptyFile", "", 0, "no 'agents N' line"},
      // Found by fuzz/graph_file_fuzz: finite weights whose sum K_ii is infinite were accepted.
      {"WeightsOverflow", "agents 2\nsource 1\nedge 2 1 1e308\nsource 2 1e308\n", 4,
       "the weights into agent 2 add up to more than 1.79769e+308"},
      // Found by fuzz/graph_file_fuzz: control characters were copied into the message.
      {"ControlCharacter", "agents 3\nsource 3\nedge 1 2 \x1b[31m\n", 3, "bad number '\\x1b[31m'"},
  };
  return cases;
}

void PrintTo(const BadGraphCase& c, std::ostream* out) { *out << c.name; }

std::string BadGraphCaseName(const ::testing::TestParamInfo<BadGraphCase>& param) {
  return param.param.name;
}

std::string ExpectedMessage(const BadGraphCase& c, const std::string& file) {
  return file + (c.line > 0 ? ":" + std::to_string(c.line) : std::string()) + ": " + c.message;
}

}  // namespace dsr::test
