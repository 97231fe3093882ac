// DDS Security (--secure DIR): a secure run gives the reference's bits; a participant without a
// certificate of the run's CA neither reads nor injects anything; a certified agent cannot open
// another agent's topics; a missing file is named before any DDS work.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"
#include "process_test.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
namespace fs = std::filesystem;
using std::chrono::seconds;

// The certificates of the paper's 5x5 grid, made once by the script the README documents: the
// run's (streams under access control only, the default), the same CA's files with signed and
// with encrypted streams, and a foreign CA's, for an intruder whose certificate is valid but not
// ours.
class Security : public ProcessTest {
 protected:
  Security() : ProcessTest("sec") {}
  static void SetUpTestSuite() {
    certificates_ = fs::temp_directory_path() / ("dsr-security-" + std::to_string(getpid()));
    fs::create_directories(certificates_);
    MakeCertificates("run");
    MakeCertificates("signed", "SIGN");
    MakeCertificates("encrypted", "ENCRYPT");
    MakeCertificates("foreign");
  }
  static void TearDownTestSuite() { fs::remove_all(certificates_); }
  static void MakeCertificates(const std::string& name, const std::string& streams = "NONE") {
    ProcessGroup group;
    const std::string log = (certificates_ / (name + ".log")).string();
    group.Spawn("make-security.sh", {DSR_MAKE_SECURITY, "--graph", "grid:5x5", "--out",
                                     (certificates_ / name).string(), "--stream-protection", streams,
                                     "--dsr-sim", DSR_SIM},
                log);
    ASSERT_TRUE(group.WaitAll(seconds(120))) << ReadFile(log);
    ASSERT_EQ(group.at("make-security.sh").status, 0) << ReadFile(log);
  }
  static std::string Certificates(const std::string& name) { return (certificates_ / name).string(); }

  void SetUp() override {
    ProcessTest::SetUp();
    // The programs' own discovery (graph, under --secure); the intruders announce themselves to
    // every participant id. A handshake retried on a loaded machine can hold the start barrier
    // well past the default.
    run_ = WithRun({"--ready-timeout", "90"});
  }

  std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more) const {
    args.insert(args.end(), more.begin(), more.end());
    args.insert(args.end(), run_.begin(), run_.end());
    return args;
  }
  // A dsr-security-probe, started in `group`, log `name`.log, on a participant id past the
  // run's 0..27 (the ids, so the ports, of the source, the agents and the monitors).
  void SpawnProbe(ProcessGroup& group, const std::string& name, const std::vector<std::string>& args) {
    const std::string id = std::to_string(30 + probes_++);
    group.Spawn(name, With({DSR_PROBE, "--participant-id", id}, args), Path(name + ".log"));
  }
  // Runs the secure 5x5 network to the end with the files of `certificates` and checks it
  // against dsr-sim.
  void ExpectSecureRunIsBitIdentical(const std::vector<std::string>& scenario,
                                     const std::string& certificates = "run") {
    ProcessGroup network;
    std::vector<std::string> options = scenario;
    options.insert(options.end(), {"--secure", Certificates(certificates)});
    NetworkStart start;
    start.run_options = run_;
    StartNetwork(network, 25, options, start);
    EXPECT_TRUE(network.WaitAll(seconds(150))) << "some process had to be killed";
    for (const Child& c : network.children())
      EXPECT_EQ(c.status, 0) << c.name << " exited with " << c.status << ":\n" << ReadFile(c.log);
    const std::string reference = ReferenceCsv(scenario);
    ASSERT_FALSE(reference.empty());
    const std::string csv = ReadFile(Path("run.csv"));
    ASSERT_FALSE(csv.empty()) << "the monitor wrote no CSV";
    EXPECT_TRUE(SameBytes(csv, reference)) << "the secure run differs from dsr-sim";
    for (const Child& c : network.children())
      EXPECT_EQ(ReadFile(c.log).find("dropped"), std::string::npos) << c.name << ":\n" << ReadFile(c.log);
  }

  static fs::path certificates_;
  std::vector<std::string> run_;  // the run options, with a longer barrier wait
  int probes_ = 0;
};

fs::path Security::certificates_;

TEST_F(Security, ASecureRunIsBitIdenticalToTheReference) {
  ExpectSecureRunIsBitIdentical({"--graph", "grid:5x5", "--steps", "400"});
  EXPECT_TRUE(SharedMemoryLeft().empty()) << "/dev/shm entries left behind";
}

// Signed or encrypted streams travel by transport (Fast DDS shares no protected sample), each
// sample decoded by its reader: the same bits.
TEST_F(Security, SignedAndEncryptedStreamsGiveTheSameBits) {
  ExpectSecureRunIsBitIdentical({"--graph", "grid:5x5", "--steps", "300"}, "signed");
  ExpectSecureRunIsBitIdentical({"--graph", "grid:5x5", "--steps", "300"}, "encrypted");
}

// Intruders join first and stay for the whole run: one with no certificate at all, one with a
// valid certificate of another CA. Each writes forged states of agent 5 and listens to topics of
// the run. Neither ever matches an endpoint, receives a sample or changes a bit of the run.
TEST_F(Security, ParticipantsWithoutACertificateOfTheRunsCaNeitherReadNorInject) {
  ProcessGroup intruders;
  SpawnProbe(intruders, "unsecured", {"--write", "state/5", "--read", "state/1", "state/4", "source", "record",
                                      "control/down", "control/up"});
  SpawnProbe(intruders, "foreign", {"--secure", Certificates("foreign"), "--as", "agent-5", "--write",
                                    "state/5", "--read", "state/4", "control/down"});
  for (const char* name : {"unsecured", "foreign"})
    ASSERT_TRUE(WaitForText(Path(std::string(name) + ".log"), "probe: ready", seconds(60)))
        << ReadFile(Path(std::string(name) + ".log"));

  ExpectSecureRunIsBitIdentical({"--graph", "grid:5x5", "--steps", "1500"});

  for (Child& c : intruders.children()) kill(c.pid, SIGTERM);
  ASSERT_TRUE(intruders.WaitAll(seconds(30)));
  for (const Child& c : intruders.children()) {
    EXPECT_EQ(c.status, 0) << c.name << ":\n" << ReadFile(c.log);
    EXPECT_NE(ReadFile(c.log).find("probe: matched 0, samples 0"), std::string::npos)
        << c.name << ":\n" << ReadFile(c.log);
  }
  EXPECT_TRUE(SharedMemoryLeft().empty()) << "/dev/shm entries left behind";
}

// Agent 1's certificate and permissions are valid, but they grant only agent 1's own topics:
// Fast DDS refuses to create a writer on agent 5's state or a reader on a non-neighbour's.
TEST_F(Security, AnAgentMayNeitherPublishAnotherAgentsStateNorReadANonNeighbour) {
  ProcessGroup probes;
  const std::string run = Certificates("run");
  SpawnProbe(probes, "impersonator", {"--secure", run, "--as", "agent-1", "--write", "state/5"});
  SpawnProbe(probes, "eavesdropper", {"--secure", run, "--as", "agent-1", "--read", "state/25"});
  // The same probe within agent 5's own permissions is accepted: the refusals above are theirs.
  SpawnProbe(probes, "agent-5", {"--secure", run, "--as", "agent-5", "--write", "state/5", "--read",
                                 "state/4", "control/down"});
  ASSERT_TRUE(WaitForText(Path("agent-5.log"), "probe: ready", seconds(60))) << ReadFile(Path("agent-5.log"));
  kill(probes.at("agent-5").pid, SIGTERM);
  ASSERT_TRUE(probes.WaitAll(seconds(60)));

  EXPECT_EQ(probes.at("agent-5").status, 0) << ReadFile(Path("agent-5.log"));
  const std::string impersonator = ReadFile(Path("impersonator.log"));
  EXPECT_EQ(probes.at("impersonator").status, 2) << impersonator;
  EXPECT_NE(impersonator.find("dsr-security-probe: cannot create a writer on state/5: not allowed by " + run +
                              "/agent-1/permissions.smime"),
            std::string::npos)
      << impersonator;
  EXPECT_EQ(impersonator.find("probe: ready"), std::string::npos) << impersonator;
  const std::string eavesdropper = ReadFile(Path("eavesdropper.log"));
  EXPECT_EQ(probes.at("eavesdropper").status, 2) << eavesdropper;
  EXPECT_NE(eavesdropper.find("dsr-security-probe: cannot create a reader on state/25"), std::string::npos)
      << eavesdropper;
  EXPECT_TRUE(SharedMemoryLeft().empty()) << "/dev/shm entries left behind";
}

// The start of a participant's key, as Fast DDS 2.9's PKI-DH derives it from its certificate
// (adjust_participant_key in PKIDH.cpp): a set top bit, then 47 bits of the SHA-256 of the DER of
// the certificate's subject.
std::array<unsigned char, 6> ParticipantKeyOf(const fs::path& certificate) {
  std::array<unsigned char, 6> key{};
  FILE* file = std::fopen(certificate.c_str(), "r");
  if (file == nullptr) ADD_FAILURE() << "cannot read " << certificate;
  if (file == nullptr) return key;
  X509* x509 = PEM_read_X509(file, nullptr, nullptr, nullptr);
  std::fclose(file);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (x509 == nullptr || !X509_NAME_digest(X509_get_subject_name(x509), EVP_sha256(), md, &length)) {
    ADD_FAILURE() << "not a certificate: " << certificate;
  } else {
    key[0] = static_cast<unsigned char>(0x80 | (md[0] >> 1));
    for (int i = 1; i < 6; ++i) key[i] = static_cast<unsigned char>((md[i - 1] << 7) | (md[i] >> 1));
  }
  X509_free(x509);
  return key;
}

// Of two participants the lower key sends the handshake request and keeps its final message for
// as long as the other lives, in a history of at most 100. The source and the monitor know every
// agent, so their keys must sort above all the agents': the agents start every handshake.
TEST_F(Security, TheSourceAndTheMonitorAnswerEveryAgentsHandshake) {
  const fs::path run = Certificates("run");
  for (const char* hub : {"source", "monitor"}) {
    const auto hub_key = ParticipantKeyOf(run / hub / "cert.pem");
    for (int id = 1; id <= 25; ++id) {
      const std::string agent = "agent-" + std::to_string(id);
      EXPECT_LT(ParticipantKeyOf(run / agent / "cert.pem"), hub_key) << agent << " against the " << hub;
    }
  }
}

// Every program checks the files of its own identity before it creates a participant, and
// refuses an option Fast DDS 2.9 cannot combine with security rather than ignoring it.
TEST_F(Security, AMissingFileOrAnIncompatibleOptionIsNamedInOneLineBeforeAnyDdsWork) {
  const fs::path partial = dir() / "partial";
  fs::copy(Certificates("run"), partial, fs::copy_options::recursive);
  fs::remove(partial / "agent-3" / "key.pem");
  ProcessGroup group;
  group.Spawn("agent 3", With({DSR_AGENT, "--id", "3", "--graph", "grid:5x5", "--secure", partial.string()}, {}),
              Path("agent-3.log"));
  group.Spawn("agent 4", {DSR_AGENT, "--id", "4", "--graph", "grid:5x5", "--secure", Certificates("run"),
                          "--discovery", "server", "--run-id", run_id(), "--domain", std::to_string(domain())},
              Path("agent-4.log"));
  group.Spawn("agent 5", {DSR_AGENT, "--id", "5", "--graph", "grid:5x5", "--secure", Certificates("run"),
                          "--topics", "per-receiver", "--run-id", run_id(), "--domain", std::to_string(domain())},
              Path("agent-5.log"));
  ASSERT_TRUE(group.WaitAll(seconds(60)));
  EXPECT_EQ(group.at("agent 3").status, 2);
  EXPECT_EQ(ReadFile(Path("agent-3.log")), "dsr-agent: --secure " + partial.string() + ": cannot read " +
                                               partial.string() +
                                               "/agent-3/key.pem (make the files with security/make-security.sh)\n");
  EXPECT_EQ(group.at("agent 4").status, 2);
  EXPECT_EQ(ReadFile(Path("agent-4.log")),
            "dsr-agent: --discovery server: Fast DDS 2.9 has no secure discovery server; use --discovery "
            "graph or simple with --secure\n");
  EXPECT_EQ(group.at("agent 5").status, 2);
  EXPECT_EQ(ReadFile(Path("agent-5.log")),
            "dsr-agent: --topics per-receiver: not with --secure (on a shared inbox DDS Security cannot tell "
            "which in-neighbour wrote a state); use --topics per-sender\n");
}

}  // namespace
}  // namespace dsr::test
