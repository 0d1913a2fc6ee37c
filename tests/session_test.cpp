// FunnelRAS-Session: a synthesis request that names a page's session supersedes the one of that
// session still in hand, which stops at once (before the newer one waits for a CPU slot) and
// answers what it has, with a warning that says why; other sessions, and requests in none, are
// left alone; a bad header is a 400 naming it. No test here measures speed: each waits for an
// event (the server's load, an answer), with bounds far beyond it.

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <string>

#include "funnelras/http_server.h"
#include "server_util.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras {
namespace {

using http_test::ExamplesOptions;
using http_test::Health;
using http_test::PaperFig;
using http_test::RunningServer;
using http_test::WaitFor;
using Json = nlohmann::json;
using std::chrono::milliseconds;

// paper-fig with starts whose synthesis takes minutes (each fails after seconds, and there are
// many), so within LongBudget's minute it ends only when something stops it.
std::string SessionSlowScenario() {
  Json scenario = PaperFig();
  scenario["target"]["lower"] = {4.0, 4.25};
  scenario["target"]["upper"] = {4.5, 4.75};
  scenario["params"]["algorithm"]["strategy"] = "paper";
  scenario["params"]["circumvent"]["early_window"] = "paper";
  const Json slow = scenario["starts"][0];
  scenario["starts"] = Json::array();
  for (int copy = 0; copy < 8; ++copy) scenario["starts"].push_back(slow);
  return scenario.dump();
}

struct Answer {
  int status = 0;
  Json body;
};

Answer Post(const RunningServer& running, const std::string& body, const httplib::Headers& headers) {
  auto client = running.Client();
  const httplib::Result result = client.Post("/api/v1/synthesize", headers, body, "application/json");
  if (!result) return {};
  return {result->status, Json::parse(result->body, nullptr, false)};
}

bool Warns(const Json& result, const std::string& text) {
  for (const auto& warning : result.value("warnings", Json::array())) {
    if (warning.get<std::string>().find(text) != std::string::npos) return true;
  }
  return false;
}

// A minute: far longer than the tests' events take, and the longest a failing test waits for
// the slow request it started before it can end.
ServerOptions LongBudget(int threads) {
  ServerOptions options = ExamplesOptions();
  options.threads = threads;
  options.limits.budget = milliseconds(60000);
  return options;
}

// One CPU slot, held by the stale request: the newer one gets it because it stopped the stale
// one first, not after the stale one's minutes.
TEST(Session, ANewerRequestStopsTheOneInHandAndTakesItsSlot) {
  RunningServer running(LongBudget(1));
  const httplib::Headers page = {{"FunnelRAS-Session", "page-1"}};
  auto stale = std::async(std::launch::async, [&] { return Post(running, SessionSlowScenario(), page); });
  ASSERT_TRUE(WaitFor([&] { return Health(running)["load"]["cpu"]["busy"] == 1; }));
  EXPECT_EQ(Health(running)["load"]["sessions"]["open"], 1);

  const Answer newer = Post(running, PaperFig().dump(), page);
  ASSERT_EQ(newer.status, 200) << newer.body.dump().substr(0, 300);
  EXPECT_EQ(newer.body["stopped"], false) << newer.body["warnings"];
  ASSERT_EQ(stale.wait_for(std::chrono::seconds(60)), std::future_status::ready);
  const Answer old = stale.get();
  ASSERT_EQ(old.status, 200) << old.body.dump().substr(0, 300);
  EXPECT_EQ(old.body["stopped"], true);
  EXPECT_TRUE(Warns(old.body, "a newer request of this session (FunnelRAS-Session) superseded it"))
      << old.body["warnings"];
  const Json sessions = Health(running)["load"]["sessions"];
  EXPECT_EQ(sessions["superseded"], 1) << sessions;
  EXPECT_EQ(sessions["entered"], 2) << sessions;
  EXPECT_EQ(sessions["open"], 0) << sessions;
}

// Another session's request, or one in no session, leaves the one in hand running.
TEST(Session, OtherSessionsAndRequestsInNoneLeaveItRunning) {
  RunningServer running(LongBudget(2));
  auto slow = std::async(std::launch::async, [&] {
    return Post(running, SessionSlowScenario(), {{"FunnelRAS-Session", "a"}});
  });
  ASSERT_TRUE(WaitFor([&] { return Health(running)["load"]["sessions"]["open"] == 1; }));
  for (const httplib::Headers& headers : {httplib::Headers{{"FunnelRAS-Session", "b"}}, httplib::Headers{}}) {
    const Answer other = Post(running, PaperFig().dump(), headers);
    ASSERT_EQ(other.status, 200) << other.body.dump().substr(0, 300);
    EXPECT_EQ(other.body["stopped"], false);
  }
  EXPECT_EQ(slow.wait_for(milliseconds(0)), std::future_status::timeout);
  EXPECT_EQ(Health(running)["load"]["sessions"]["superseded"], 0);
  // Ended the way the page ends it.
  EXPECT_EQ(Post(running, PaperFig().dump(), {{"FunnelRAS-Session", "a"}}).status, 200);
  ASSERT_EQ(slow.wait_for(std::chrono::seconds(60)), std::future_status::ready);
  EXPECT_EQ(slow.get().body["stopped"], true);
}

TEST(Session, ABadHeaderIsA400NamingIt) {
  RunningServer running(ExamplesOptions());
  const std::string too_long(65, 'x');
  for (const httplib::Headers& headers :
       {httplib::Headers{{"FunnelRAS-Session", "a b"}}, httplib::Headers{{"FunnelRAS-Session", "é"}},
        httplib::Headers{{"FunnelRAS-Session", too_long}},
        httplib::Headers{{"FunnelRAS-Session", "a"}, {"FunnelRAS-Session", "b"}}}) {
    const Answer refused = Post(running, PaperFig().dump(), headers);
    const std::string text = refused.body.dump().substr(0, 300);
    ASSERT_EQ(refused.status, 400) << text;
    EXPECT_NE(refused.body.value("type", "").find("invalid-header"), std::string::npos) << text;
    EXPECT_NE(refused.body.value("detail", "").find("FunnelRAS-Session"), std::string::npos) << text;
  }
  EXPECT_EQ(Health(running)["load"]["sessions"]["entered"], 0);
}

}  // namespace
}  // namespace funnelras
