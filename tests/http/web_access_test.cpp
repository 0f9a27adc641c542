// Who may act through the web view, and over what: one token per operator, revoked
// by editing the tokens file while the server runs; refusals logged (rate-limited)
// and counted; HTTPS with a certificate, checked by a verifying client.
#include "fleet/http/view_server.hpp"  // first: httplib.h defines macros Eigen's headers trip on

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

namespace fleet::http {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kAlice = "alice-token-0123456789";
const std::string kBob = "bob-token-abcdefghijkl";

std::string reason_of(const httplib::Result& r) { return r ? json::parse(r->body).value("reason", "") : "no answer"; }

class WebAccessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fleet_web_access_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "web");
    std::ofstream(dir_ / "web" / "index.html") << "<html>fleet</html>";
    loop_ = std::thread([this] {
      while (!stop_) {
        goals_.drain([](const std::string&, const Vec2&) {
          return GoalOutcome{GoalOutcome::Kind::Accepted, "web goal accepted"};
        });
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  void TearDown() override {
    server_.reset();
    stop_ = true;
    loop_.join();
    fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }
  ViewServerOptions options() {
    ViewServerOptions o;
    o.port = 0;
    o.assets_dir = path("web");
    o.warn = [this](const std::string& l) {
      std::lock_guard<std::mutex> lock(log_m_);
      warnings_.push_back(l);
    };
    o.info = [this](const std::string& l) {
      std::lock_guard<std::mutex> lock(log_m_);
      infos_.push_back(l);
    };
    return o;
  }
  void start_with_tokens_file() {
    write("tokens", "# operators of the test\nalice " + kAlice + "\n\nbob " + kBob + "\n");
    ViewServerOptions o = options();
    o.tokens_file = path("tokens");
    server_ = std::make_unique<ViewServer>(view_, goals_, o);
  }
  httplib::Result goal(const std::string& token) {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(5, 0);
    httplib::Headers h;
    if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
    return c.Post("/api/goal", h, R"({"agent":"a","x":1,"y":2})", "application/json");
  }
  std::vector<std::string> warnings() {
    std::lock_guard<std::mutex> lock(log_m_);
    return warnings_;
  }
  std::vector<std::string> infos() {
    std::lock_guard<std::mutex> lock(log_m_);
    return infos_;
  }
  static int count_with(const std::vector<std::string>& lines, const std::string& part) {
    int n = 0;
    for (const auto& l : lines) n += l.find(part) != std::string::npos;
    return n;
  }

  fs::path dir_;
  LiveView view_{R"({"name":"doorway","walls":[]})"};
  GoalInbox goals_;
  std::atomic<bool> stop_{false};
  std::thread loop_;
  std::unique_ptr<ViewServer> server_;
  std::mutex log_m_;
  std::vector<std::string> warnings_, infos_;
};

TEST(OperatorTokensFile, LinesAreParsedAndEveryMistakeIsNamedWithItsLine) {
  const auto ok = parse_operator_tokens("# who\nalice " + kAlice + "\r\n  \nbob\t" + kBob + "\n", "f");
  ASSERT_EQ(ok.size(), 2u);
  EXPECT_EQ(ok[0].name, "alice");
  EXPECT_EQ(ok[1].token, kBob);
  auto error = [](const std::string& text) {
    try {
      parse_operator_tokens(text, "tokens.txt");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("alice\n"), "tokens.txt, line 1: expected 'NAME TOKEN', got only 'alice'");
  EXPECT_EQ(error("alice " + kAlice + " x\n"), "tokens.txt, line 1: expected 'NAME TOKEN', got more than two fields");
  EXPECT_EQ(error("#\nalice short\n"), "tokens.txt, line 2: the token of 'alice' must have 16-256 characters, it has 5");
  EXPECT_NE(error("al/ice " + kAlice + "\n").find("line 1: the operator's name must have"), std::string::npos);
  EXPECT_EQ(error("alice " + kAlice + "\nalice " + kBob + "\n"), "tokens.txt, line 2: the operator 'alice' is given twice");
  EXPECT_EQ(error("alice " + kAlice + "\nbob " + kAlice + "\n"),
            "tokens.txt, line 2: 'bob' has the token of 'alice': one token per operator");
}

TEST_F(WebAccessTest, EachOperatorHasATokenAndTheLogNamesWhoSentAGoal) {
  start_with_tokens_file();
  EXPECT_EQ(goal(kAlice)->status, 200);
  EXPECT_EQ(goal(kBob)->status, 200);
  EXPECT_EQ(count_with(infos(), "operator 'alice' (127.0.0.1): web goal accepted"), 1);
  EXPECT_EQ(count_with(infos(), "operator 'bob' (127.0.0.1): web goal accepted"), 1);
  EXPECT_TRUE(warnings().empty());
}

TEST_F(WebAccessTest, DeletingAnOperatorsLineRevokesTheTokenAtTheNextRequestAndNoOtherOne) {
  start_with_tokens_file();
  ASSERT_EQ(goal(kAlice)->status, 200);
  write("tokens", "bob " + kBob + "\n");  // no restart
  const auto r = goal(kAlice);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(reason_of(r), "this token was revoked");
  EXPECT_EQ(goal(kBob)->status, 200);
  EXPECT_EQ(count_with(infos(), "changed: 1 operators; revoked: alice"), 1);
  EXPECT_EQ(count_with(warnings(), "refused POST /api/goal from 127.0.0.1: the revoked token of operator 'alice'"), 1);
  EXPECT_EQ(server_->refusals().count(Refusal::RevokedToken), 1u);
  write("tokens", "bob " + kBob + "\nalice " + kAlice + "\n");  // given back
  EXPECT_EQ(goal(kAlice)->status, 200);
}

TEST_F(WebAccessTest, AMalformedOrMissingTokensFileRefusesEveryTokenUntilItIsFixed) {
  start_with_tokens_file();
  write("tokens", "alice " + kAlice + "\nbob\n");
  auto r = goal(kAlice);
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(reason_of(r).find("tokens file is malformed"), std::string::npos) << reason_of(r);
  EXPECT_EQ(count_with(warnings(), "line 2: expected 'NAME TOKEN', got only 'bob': every token is refused"), 1);
  fs::remove(dir_ / "tokens");
  EXPECT_EQ(goal(kBob)->status, 401);
  EXPECT_EQ(count_with(warnings(), "cannot be read: every token is refused"), 1);
  write("tokens", "alice " + kAlice + "\n");
  EXPECT_EQ(goal(kAlice)->status, 200);
  EXPECT_EQ(goal(kBob)->status, 401);
  EXPECT_EQ(server_->refusals().count(Refusal::TokensFileUnusable), 2u);
}

TEST_F(WebAccessTest, AFloodOfWrongTokensLeavesOneLogLineAndIsCountedWhole) {
  ViewServerOptions o = options();
  o.token = kAlice;
  server_ = std::make_unique<ViewServer>(view_, goals_, o, nullptr);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(goal("not-the-token-" + std::to_string(1000000 + i))->status, 401);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(goal("")->status, 401);
  EXPECT_EQ(count_with(warnings(), "refused POST /api/goal from 127.0.0.1: wrong token"), 1);
  EXPECT_EQ(count_with(warnings(), "refused POST /api/goal from 127.0.0.1: no token"), 1);
  EXPECT_EQ(warnings().size(), 2u);
  EXPECT_EQ(server_->refusals().count(Refusal::WrongToken), 50u);
  EXPECT_EQ(server_->refusals().count(Refusal::NoToken), 5u);
  EXPECT_EQ(goal(kAlice)->status, 200);
}

TEST(RefusalLog, OneLinePerAddressAndKindPerIntervalSayingHowManyWereHeldBack) {
  std::vector<std::string> lines;
  RefusalLog log([&](const std::string& l) { lines.push_back(l); }, 10.0);
  for (int i = 0; i < 5; ++i) log.refused(Refusal::WrongToken, "10.0.0.1", "POST /api/goal", "wrong token", 100.0 + i);
  log.refused(Refusal::WrongToken, "10.0.0.2", "POST /api/goal", "wrong token", 101.0);
  log.refused(Refusal::NoToken, "10.0.0.1", "POST /api/tasks", "no token", 101.0);
  log.refused(Refusal::WrongToken, "10.0.0.1", "POST /api/goal", "wrong token", 110.5);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "web view refused POST /api/goal from 10.0.0.1: wrong token");
  EXPECT_EQ(lines[3], "web view refused POST /api/goal from 10.0.0.1: wrong token (and 4 more like it since the last line)");
  log.refused(Refusal::NoToken, "10.0.0.3", "POST /api/tasks/x\nforged line/cancel", "no token", 101.0);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[4], "web view refused POST /api/tasks/x?forged line/cancel from 10.0.0.3: no token")
      << "a client's request line must not put control characters into the log";
  EXPECT_EQ(log.total(), 9u);
  EXPECT_NE(log.prometheus().find("fleet_web_refused_total{reason=\"wrong_token\"} 7\n"), std::string::npos);
  EXPECT_NE(log.prometheus().find("fleet_web_refused_total{reason=\"no_token\"} 2\n"), std::string::npos);
}

// A self-signed certificate for 127.0.0.1 made with the openssl tool.
bool make_certificate(const std::string& dir, const std::string& name) {
  const std::string cmd = "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 -subj "
                          "/CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 -keyout " +
                          dir + "/" + name + ".key -out " + dir + "/" + name + ".pem >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

TEST_F(WebAccessTest, WithACertificateTheViewServesHttpsThatAVerifyingClientAccepts) {
  ASSERT_TRUE(make_certificate(dir_.string(), "web")) << "the openssl tool is needed (deploy/install-deps.sh)";
  ViewServerOptions o = options();
  o.token = kAlice;
  o.cert_file = path("web.pem");
  o.key_file = path("web.key");
  server_ = std::make_unique<ViewServer>(view_, goals_, o);
  EXPECT_EQ(server_->url().rfind("https://127.0.0.1:", 0), 0u) << server_->url();
  httplib::SSLClient tls("127.0.0.1", server_->port());
  tls.set_ca_cert_path(path("web.pem"));
  tls.enable_server_certificate_verification(true);
  const auto world = tls.Get("/api/world");
  ASSERT_TRUE(world) << httplib::to_string(world.error());
  EXPECT_EQ(world->body, R"({"name":"doorway","walls":[]})");
  const auto r = tls.Post("/api/goal", {{"Authorization", "Bearer " + kAlice}}, R"({"agent":"a","x":1,"y":2})",
                          "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  // Plain HTTP gets no answer from it, and a client that trusts another certificate refuses it.
  httplib::Client plain("127.0.0.1", server_->port());
  plain.set_read_timeout(2, 0);
  EXPECT_FALSE(plain.Get("/api/world"));
  ASSERT_TRUE(make_certificate(dir_.string(), "other"));
  httplib::SSLClient wary("127.0.0.1", server_->port());
  wary.set_ca_cert_path(path("other.pem"));
  wary.enable_server_certificate_verification(true);
  EXPECT_FALSE(wary.Get("/api/world"));
}

TEST_F(WebAccessTest, BadCertificatesAndKeysAreNamedBeforeAnythingListens) {
  ASSERT_TRUE(make_certificate(dir_.string(), "web"));
  ASSERT_TRUE(make_certificate(dir_.string(), "other"));
  write("junk.pem", "not a certificate\n");
  ASSERT_EQ(std::system(("openssl pkey -in " + path("web.key") + " -aes256 -passout pass:secret -out " +
                         path("locked.key") + " >/dev/null 2>&1")
                            .c_str()),
            0);
  auto error = [&](const std::string& cert, const std::string& key) {
    try {
      check_tls_files(cert, key);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(path("web.pem"), path("web.key")), "no error");
  EXPECT_EQ(error("", ""), "no error");
  EXPECT_EQ(error(path("web.pem"), ""), "HTTPS needs both --http-cert and --http-key (--http-key is missing)");
  EXPECT_EQ(error(path("none.pem"), path("web.key")), "--http-cert " + path("none.pem") + ": cannot be read");
  EXPECT_EQ(error(path("junk.pem"), path("web.key")).rfind("--http-cert " + path("junk.pem") + ": not a PEM certificate", 0), 0u);
  EXPECT_EQ(error(path("web.pem"), path("locked.key")),
            "--http-key " + path("locked.key") + ": not an unencrypted PEM private key (the daemon takes no passphrase)");
  EXPECT_EQ(error(path("web.pem"), path("other.key")),
            "--http-key " + path("other.key") + " is not the key of the certificate in " + path("web.pem"));
  ViewServerOptions o = options();
  o.token = kAlice;
  o.cert_file = path("web.pem");
  o.key_file = path("other.key");
  EXPECT_THROW(ViewServer(view_, goals_, o), std::runtime_error);
}

}  // namespace
}  // namespace fleet::http
