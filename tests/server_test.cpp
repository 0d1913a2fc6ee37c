// The HTTP server in-process on an ephemeral loopback port, driven by a real client: every
// route, the OpenAPI document against the route table and against real responses, every
// kind of bad request, the bounds, static files, concurrency and shutdown.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/export.h"
#include "funnelras/http_server.h"
#include "funnelras/synthesize.h"
#include "map_command.h"
#include "server_util.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/render.h"
#endif

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras {

// From server/cli/serve_command.h, which is private to the command line's library.
int RunServeCommand(int argc, char** argv);

namespace {

namespace fs = std::filesystem;
using http_test::kSentinel;
using http_test::PaperFig;
using http_test::RawExchange;
using http_test::RawStatus;
using http_test::ReadText;
using http_test::RunningServer;
using http_test::WebTree;
using http_test::WithoutTiming;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kTestMaxBody = 64 * 1024;

// What POST /api/v1/snapshot answers here: 200 with the renderer and a GL context, 503 with
// the renderer but no context, 501 in a build without the renderer.
int SnapshotStatus() {
#ifdef FUNNELRAS_HAVE_RENDER
  static const int status = [] {
    try {
      render::Renderer renderer;
      return 200;
    } catch (const render::RenderError&) {
      return 503;
    }
  }();
  return status;
#else
  return 501;
#endif
}

// ---- The OpenAPI document's schemas, checked by a real JSON Schema 2020-12 validator ----

// tests/validate_json.py (python3-jsonschema) with the document, started once and asked over
// two pipes, one JSON line per check: a Python start per check would cost more than the tests.
class SchemaValidator {
 public:
  explicit SchemaValidator(const Json& document) : document_(document) {
    static int count = 0;
    file_ = fs::temp_directory_path() / ("funnelras-openapi-" + std::to_string(getpid()) + "-" +
                                         std::to_string(++count) + ".json");
    std::ofstream(file_) << document.dump();
    int to_child[2], from_child[2];
    if (pipe(to_child) != 0 || pipe(from_child) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, to_child[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, from_child[1], STDOUT_FILENO);
    for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) {
      posix_spawn_file_actions_addclose(&actions, fd);
    }
    std::string python = FUNNELRAS_PYTHON, script = FUNNELRAS_VALIDATE_JSON, doc = file_.string();
    char* argv[] = {python.data(), script.data(), doc.data(), nullptr};
    const int spawned = posix_spawn(&pid_, python.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(to_child[0]);
    close(from_child[1]);
    if (spawned != 0) pid_ = -1;
    // A validator that died must fail the check that asks it, not kill the test with SIGPIPE.
    std::signal(SIGPIPE, SIG_IGN);
    to_ = fdopen(to_child[1], "w");
    from_ = fdopen(from_child[0], "r");
  }
  ~SchemaValidator() {
    std::fclose(to_);  // end of input: the script exits
    std::fclose(from_);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
    fs::remove(file_);
  }
  SchemaValidator(const SchemaValidator&) = delete;
  SchemaValidator& operator=(const SchemaValidator&) = delete;

  const Json& document() const { return document_; }

  // The errors of `instance` against the schema at `pointer` in the document, each as
  // "<pointer into the instance>: <message>"; empty when it is valid.
  std::vector<std::string> Problems(const std::string& pointer, const Json& instance) {
    const std::string request = Json{{"schema", pointer}, {"instance", instance}}.dump() + "\n";
    std::string answer;
    if (pid_ > 0 && std::fputs(request.c_str(), to_) >= 0 && std::fflush(to_) == 0) {
      char* line = nullptr;
      std::size_t capacity = 0;
      if (getline(&line, &capacity, from_) > 0) answer = line;
      std::free(line);
    }
    if (answer.empty()) {
      return {std::string("tests/validate_json.py (run by ") + FUNNELRAS_PYTHON +
              ") gave no answer: see its message above"};
    }
    std::vector<std::string> problems;
    for (const auto& error : Json::parse(answer)) {
      problems.push_back(error["path"].get<std::string>() + ": " +
                         error["message"].get<std::string>());
    }
    return problems;
  }

 private:
  Json document_;
  fs::path file_;
  pid_t pid_ = -1;
  std::FILE* to_ = nullptr;
  std::FILE* from_ = nullptr;
};

// The errors of `value` against the schema at `pointer` in the OpenAPI document `doc`.
std::vector<std::string> SchemaProblems(const std::string& pointer, const Json& value,
                                        const Json& doc) {
  static std::unique_ptr<SchemaValidator> validator;
  if (!validator || validator->document() != doc) {
    validator.reset();
    validator = std::make_unique<SchemaValidator>(doc);
  }
  return validator->Problems(pointer, value);
}

std::string Join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& line : lines) out += line + "\n";
  return out;
}

// Every "$ref" in the document points at something that exists.
void CollectRefs(const Json& node, std::vector<std::string>* refs) {
  if (node.is_object()) {
    for (const auto& [key, member] : node.items()) {
      if (key == "$ref" && member.is_string()) refs->push_back(member.get<std::string>());
      CollectRefs(member, refs);
    }
  } else if (node.is_array()) {
    for (const auto& member : node) CollectRefs(member, refs);
  }
}

std::string MediaType(const std::string& content_type) {
  return content_type.substr(0, content_type.find(';'));
}

// ---- Fixture ----

fs::path Readme() { return fs::path(FUNNELRAS_EXAMPLES_DIR).parent_path() / "README.md"; }

class ServerTest : public ::testing::Test {
 protected:
  static ServerOptions TestOptions(const WebTree& tree) {
    ServerOptions options;
    options.web_dir = tree.web();
    options.examples_dir = FUNNELRAS_EXAMPLES_DIR;
    options.readme_path = Readme();
    options.limits.max_body_bytes = kTestMaxBody;  // small, so a test body can exceed it
    options.threads = 4;
    return options;
  }

  ServerTest() : running_(TestOptions(tree_)) {}

  httplib::Result PostJson(const std::string& path, const std::string& body,
                           const std::string& content_type = "application/json") {
    auto client = running_.Client();
    return client.Post(path.c_str(), body, content_type.c_str());
  }
  httplib::Result Synthesize(const Json& scenario) {
    return PostJson("/api/v1/synthesize", scenario.dump());
  }
  httplib::Result Get(const std::string& path) {
    auto client = running_.Client();
    return client.Get(path.c_str());
  }
  const Json& openapi() { return running_.server().openapi(); }

  // A problem+json response with `status`; returns its body.
  Json ExpectProblem(const httplib::Result& result, int status) {
    EXPECT_TRUE(result) << httplib::to_string(result.error());
    if (!result) return Json();
    EXPECT_EQ(result->status, status) << result->body;
    EXPECT_EQ(result->get_header_value("Content-Type"), "application/problem+json");
    Json body = Json::parse(result->body, nullptr, false);
    EXPECT_FALSE(body.is_discarded()) << result->body;
    const auto problems = SchemaProblems("/components/schemas/Problem", body, openapi());
    EXPECT_TRUE(problems.empty()) << Join(problems) << result->body;
    EXPECT_EQ(body.value("status", 0), status);
    EXPECT_EQ(body.value("type", std::string()).rfind("urn:funnelras:problem:", 0), 0u);
    return body;
  }

  WebTree tree_;
  RunningServer running_;
};

bool HasPointer(const Json& problem, const std::string& pointer) {
  for (const auto& error : problem.value("errors", Json::array())) {
    if (error.value("pointer", std::string("\x01")) == pointer) return true;
  }
  return false;
}

bool MessageMentions(const Json& problem, const std::string& pointer, const std::string& text) {
  for (const auto& error : problem.value("errors", Json::array())) {
    if (error.value("pointer", std::string()) == pointer &&
        error.value("message", std::string()).find(text) != std::string::npos) {
      return true;
    }
  }
  return false;
}

// ---- The contract ----

TEST_F(ServerTest, RouteTableAndOpenApiPathsAgree) {
  const Json& paths = openapi()["paths"];
  const auto& routes = running_.server().routes();
  ASSERT_FALSE(routes.empty());
  for (const auto& route : routes) {
    std::string method = route.method;
    std::transform(method.begin(), method.end(), method.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    EXPECT_TRUE(paths.contains(route.path) && paths[route.path].contains(method))
        << route.method << " " << route.path << " is served but not in openapi.json";
  }
  const std::vector<std::string> kMethods = {"get",     "put",  "post",  "delete",
                                             "options", "head", "patch", "trace"};
  for (const auto& [path, item] : paths.items()) {
    for (const auto& [method, operation] : item.items()) {
      if (std::find(kMethods.begin(), kMethods.end(), method) == kMethods.end()) continue;
      std::string upper = method;
      std::transform(upper.begin(), upper.end(), upper.begin(),
                     [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
      // A named copy: clang 14 cannot capture a structured binding.
      const std::string& route = path;
      const bool served = std::any_of(routes.begin(), routes.end(), [&](const RouteInfo& r) {
        return r.method == upper && r.path == route;
      });
      EXPECT_TRUE(served) << upper << " " << path << " is in openapi.json but not served";
      EXPECT_TRUE(operation.contains("responses")) << upper << " " << path;
    }
  }
}

TEST_F(ServerTest, OpenApiDocumentIsWellFormed) {
  const auto result = Get("/api/v1/openapi.json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200);
  const Json doc = Json::parse(result->body);
  EXPECT_EQ(doc, openapi());
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.1", 0), 0u);
  std::vector<std::string> refs;
  CollectRefs(doc, &refs);
  EXPECT_GT(refs.size(), 10u);
  for (const auto& ref : refs) {
    ASSERT_EQ(ref.rfind("#/", 0), 0u) << ref;
    EXPECT_TRUE(doc.contains(Json::json_pointer(ref.substr(1)))) << "dangling " << ref;
  }
  // The bounds in the schema are the ones this server enforces.
  const Json& scenario = doc["components"]["schemas"]["Scenario"]["properties"];
  EXPECT_EQ(scenario["obstacles"]["maxItems"], 256);
  EXPECT_EQ(scenario["starts"]["maxItems"], 16);
}

// A real response of every route validates against the schema the document gives for its
// status and content type.
TEST_F(ServerTest, EveryRouteAnswersAsDocumented) {
  const Json& doc = openapi();
  // A finished map job for the job routes ({id}).
  const Json map_body = {{"scenario", PaperFig()}, {"grid", 2}, {"cell_budget_ms", 2000}};
  const auto started = PostJson("/api/v1/map", map_body.dump());
  ASSERT_TRUE(started);
  ASSERT_EQ(started->status, 202) << started->body;
  const std::string job = Json::parse(started->body)["id"];
  ASSERT_TRUE(http_test::WaitFor([&] {
    const auto state = Get("/api/v1/jobs/" + job);
    return state && Json::parse(state->body)["state"] == "done";
  }));
  for (const auto& route : running_.server().routes()) {
    std::string path = std::regex_replace(route.path, std::regex(R"(\{name\})"), "paper-fig");
    path = std::regex_replace(path, std::regex(R"(\{id\})"), job);
    SCOPED_TRACE(route.method + " " + path);
    const bool starts_job = route.path == "/api/v1/map" || route.path == "/api/v1/robustness";
    const bool cancels = route.path == "/api/v1/jobs/{id}/cancel";
    const Json robustness_body = {{"scenario", PaperFig()}, {"runs", 2}};
    const Json& post_body = route.path == "/api/v1/map"          ? map_body
                            : route.path == "/api/v1/robustness" ? robustness_body
                                                                 : PaperFig();
    httplib::Result result = route.method == "GET" ? Get(path) : PostJson(path, post_body.dump());
    ASSERT_TRUE(result) << httplib::to_string(result.error());
    EXPECT_EQ(result->status, route.path == "/api/v1/snapshot" ? SnapshotStatus()
                              : starts_job || cancels         ? 202
                                                              : 200)
        << result->body.substr(0, 400);
    std::string method = route.method == "GET" ? "get" : "post";
    const Json::json_pointer operation(
        "/paths/" + std::regex_replace(route.path, std::regex("/"), "~1") + "/" + method);
    if (!doc.contains(operation)) {
      ADD_FAILURE() << "not in openapi.json";
      continue;
    }
    const std::string status = std::to_string(result->status);
    std::string response = operation.to_string() + "/responses/" + status;
    ASSERT_TRUE(doc.contains(Json::json_pointer(response)))
        << "status " << status << " is not documented";
    if (const Json& named = doc.at(Json::json_pointer(response)); named.contains("$ref")) {
      response = named["$ref"].get<std::string>().substr(1);
    }
    const std::string media = MediaType(result->get_header_value("Content-Type"));
    const std::string schema =
        response + "/content/" + std::regex_replace(media, std::regex("/"), "~1") + "/schema";
    ASSERT_TRUE(doc.contains(Json::json_pointer(schema))) << "content type " << media;
    if (media.find("json") == std::string::npos) continue;
    const Json body = Json::parse(result->body);
    const auto problems = SchemaProblems(schema, body, doc);
    EXPECT_TRUE(problems.empty()) << Join(problems);
  }
}

// A robustness job's result, a study or a replay, validates against its schema (a real JSON
// Schema validator, tests/validate_json.py).
TEST_F(ServerTest, RobustnessResultsMatchTheirSchemas) {
  const Json perturbations = {{"disturbance", 0.1}, {"noise", 0.002}, {"gain_error", 0.2}};
  const Json study_body = {{"scenario", PaperFig()}, {"runs", 4}, {"perturbations", perturbations}};
  const auto finished = [this](const Json& body) {
    const auto started = PostJson("/api/v1/robustness", body.dump());
    EXPECT_TRUE(started);
    if (!started || started->status != 202) return Json();
    const std::string url = Json::parse(started->body)["url"];
    Json state;
    EXPECT_TRUE(http_test::WaitFor([&] {
      const auto got = Get(url);
      state = got ? Json::parse(got->body) : Json();
      return state.value("state", "") == "done";
    }, std::chrono::milliseconds(60000))) << state.dump();
    const auto result = Get(url + "/result");
    return result && result->status == 200 ? Json::parse(result->body) : Json();
  };
  const Json study = finished(study_body);
  ASSERT_TRUE(study.is_object());
  EXPECT_TRUE(SchemaProblems("/components/schemas/Robustness", study, openapi()).empty())
      << Join(SchemaProblems("/components/schemas/Robustness", study, openapi()));
  const Json& worst = study["starts"][0]["summary"]["worst"];
  ASSERT_TRUE(worst.is_object()) << study["starts"].dump();
  const Json replay = finished({{"scenario", PaperFig()},
                                {"perturbations", perturbations},
                                {"replay", {{"start", 0}, {"seed", worst["seed"]}}}});
  ASSERT_TRUE(replay.is_object());
  EXPECT_TRUE(SchemaProblems("/components/schemas/RobustnessReplay", replay, openapi()).empty())
      << Join(SchemaProblems("/components/schemas/RobustnessReplay", replay, openapi()));
  // Each is only its own: a study is not a replay.
  EXPECT_FALSE(SchemaProblems("/components/schemas/RobustnessReplay", study, openapi()).empty());
}

// The streamed answer (Accept: application/x-ndjson) is documented as the 200's second media
// type, each line one ResultStreamLine; a bad query parameter is a documented 400.
TEST_F(ServerTest, EveryStreamedLineMatchesItsSchema) {
  const Json& doc = openapi();
  const std::string response = "/paths/~1api~1v1~1synthesize/post/responses/200/content/";
  ASSERT_TRUE(doc.contains(Json::json_pointer(response + "application~1x-ndjson/schema")));
  auto client = running_.Client();
  const auto result = client.Post("/api/v1/synthesize", {{"Accept", "application/x-ndjson"}},
                                  PaperFig().dump(), "application/json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body.substr(0, 300);
  EXPECT_EQ(result->get_header_value("Content-Type"), "application/x-ndjson");
  std::istringstream lines(result->body);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    SCOPED_TRACE(line.substr(0, 80));
    const auto problems =
        SchemaProblems("/components/schemas/ResultStreamLine", Json::parse(line), doc);
    EXPECT_TRUE(problems.empty()) << Join(problems);
  }
  EXPECT_EQ(count, 5);
  const Json problem = ExpectProblem(PostJson("/api/v1/synthesize?tolerance=-1", PaperFig().dump()), 400);
  EXPECT_EQ(problem["type"], "urn:funnelras:problem:invalid-parameter");
}

// The bounds route states the arena's bounds whatever the two values, refuses a bad arena
// naming its field, and a synthesis refused for a value at a bound carries the same fix.
TEST_F(ServerTest, TheBoundsRouteStatesTheArenasBoundsAndTheFix) {
  Json scenario = PaperFig();
  scenario["params"]["funnel"]["rho_inf"] = 0.2;  // beyond the bound: still answered
  const auto result = PostJson("/api/v1/bounds", scenario.dump());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const Json bounds = Json::parse(result->body)["bounds"];
  ASSERT_EQ(bounds.size(), 2u) << bounds.dump();
  EXPECT_EQ(bounds[0]["pointer"], "/params/funnel/rho_inf");
  EXPECT_NEAR(bounds[0]["below"].get<double>(), 0.25 / 4.25, 1e-12);  // paper-fig's target, by hand
  EXPECT_EQ(bounds[0]["fix"], 0.058);
  EXPECT_EQ(bounds[1]["pointer"], "/params/adaptation/mu");

  const Json refused = ExpectProblem(Synthesize(scenario), 422);
  ASSERT_FALSE(refused["errors"].empty());
  EXPECT_EQ(refused["errors"][0]["pointer"], "/params/funnel/rho_inf");
  EXPECT_EQ(refused["errors"][0]["fix"], 0.058);

  Json bad_arena = PaperFig();
  bad_arena["target"]["lower"][0] = 9.0;
  const Json problem = ExpectProblem(PostJson("/api/v1/bounds", bad_arena.dump()), 422);
  ASSERT_FALSE(problem["errors"].empty());
  EXPECT_EQ(problem["errors"][0]["pointer"].get<std::string>().rfind("/target", 0), 0u)
      << problem.dump();
  ExpectProblem(PostJson("/api/v1/bounds", "{\"model\": "), 400);
}

TEST_F(ServerTest, EveryExampleMatchesTheScenarioSchema) {
  const auto list = Get("/api/v1/examples");
  ASSERT_TRUE(list);
  ASSERT_EQ(list->status, 200);
  const Json examples = Json::parse(list->body);
  ASSERT_TRUE(examples.is_array());
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(FUNNELRAS_EXAMPLES_DIR)) {
    if (entry.path().extension() == ".json") ++files;
  }
  EXPECT_EQ(examples.size(), files);
  bool saw_paper_fig = false;
  for (const auto& example : examples) {
    const std::string name = example["name"].get<std::string>();
    SCOPED_TRACE(name);
    saw_paper_fig = saw_paper_fig || name == "paper-fig";
    EXPECT_EQ(example["file"], name + ".json");
    const auto one = Get("/api/v1/examples/" + name);
    ASSERT_TRUE(one);
    ASSERT_EQ(one->status, 200);
    EXPECT_EQ(MediaType(one->get_header_value("Content-Type")), "application/json");
    const Json scenario = Json::parse(one->body);
    EXPECT_EQ(scenario, Json::parse(ReadText(fs::path(FUNNELRAS_EXAMPLES_DIR) / (name + ".json"))));
    EXPECT_EQ(example["description"], scenario.value("description", std::string()));
    const auto problems = SchemaProblems("/components/schemas/Scenario", scenario, openapi());
    EXPECT_TRUE(problems.empty()) << Join(problems);
  }
  EXPECT_TRUE(saw_paper_fig);
}

// The map format's schema (funnelras map, no route yet) holds for a whole map and for a shard.
TEST_F(ServerTest, AMapAndAShardMatchTheMapSchema) {
  for (const std::string shard : {"0/1", "1/2"}) {
    SCOPED_TRACE(shard);
    cli::MapArgs args;
    args.scenario_path = std::string(FUNNELRAS_EXAMPLES_DIR) + "/paper-fig.json";
    args.grid = 4;
    args.shard = shard;
    args.quiet = true;
    std::ostringstream out, err;
    ASSERT_EQ(cli::RunMap(args, out, err), 0) << err.str();
    const Json map = Json::parse(out.str());
    EXPECT_EQ(map.contains("shard"), shard != "0/1");
    const auto problems = SchemaProblems("/components/schemas/Map", map, openapi());
    EXPECT_TRUE(problems.empty()) << Join(problems);
  }
  Json broken = {{"format", codec::kMapFormat}};
  EXPECT_FALSE(SchemaProblems("/components/schemas/Map", broken, openapi()).empty());
}

// Whether `problems` names the instance path `path` (the validator's "<path>: <message>").
bool Reports(const std::vector<std::string>& problems, const std::string& path) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const std::string& p) { return p.rfind(path + ": ", 0) == 0; });
}

// The validator the tests above rely on rejects what breaks a schema, at the instance path
// that breaks it, through the document's $refs.
TEST_F(ServerTest, SchemaValidatorRejectsWhatBreaksTheSchema) {
  const std::string kProblem = "/components/schemas/Problem";
  const std::string kScenario = "/components/schemas/Scenario";
  const std::string kResult = "/components/schemas/Result";
  const Json problem = {{"type", "urn:funnelras:problem:x"},
                        {"title", "t"},
                        {"status", 422},
                        {"detail", "d"},
                        {"errors", Json::array()}};
  EXPECT_EQ(SchemaProblems(kProblem, problem, openapi()), std::vector<std::string>{});
  Json broken = problem;
  broken.erase("errors");
  EXPECT_TRUE(Reports(SchemaProblems(kProblem, broken, openapi()), ""));
  broken = problem;
  broken["status"] = "422";
  EXPECT_TRUE(Reports(SchemaProblems(kProblem, broken, openapi()), "/status"));

  const Json scenario = PaperFig();
  EXPECT_EQ(SchemaProblems(kScenario, scenario, openapi()), std::vector<std::string>{});
  for (const auto& [path, edit] : std::vector<std::pair<std::string, std::function<void(Json&)>>>{
           {"", [](Json& s) { s["colour"] = "red"; }},
           {"/model", [](Json& s) { s["model"]["kind"] = "unicycle"; }},
           {"/obstacles/0", [](Json& s) { s["obstacles"][0]["shape"] = "cone"; }},
           {"/params/algorithm/horizon",
            [](Json& s) { s["params"]["algorithm"]["horizon"] = 500.0; }},
           {"/starts", [](Json& s) { s["starts"] = Json::array(); }},
       }) {
    Json bad = scenario;
    edit(bad);
    const auto problems = SchemaProblems(kScenario, bad, openapi());
    EXPECT_TRUE(Reports(problems, path)) << "expected a problem at \"" << path << "\" in\n"
                                         << Join(problems) << bad.dump();
  }

  // A real answer of the server, then the same answer with one field broken.
  const auto result = Synthesize(scenario);
  ASSERT_TRUE(result);
  Json body = Json::parse(result->body);
  EXPECT_EQ(SchemaProblems(kResult, body, openapi()), std::vector<std::string>{});
  body["runs"][0]["status"] = "maybe";
  const auto problems = SchemaProblems(kResult, body, openapi());
  EXPECT_TRUE(Reports(problems, "/runs/0/status")) << Join(problems);

  // A pointer the document does not have is an error, never a pass.
  EXPECT_FALSE(SchemaProblems("/components/schemas/Nothing", body, openapi()).empty());
}

// ---- Routes ----

TEST_F(ServerTest, HealthReportsTheLimits) {
  const auto result = Get("/api/v1/health");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200);
  const Json health = Json::parse(result->body);
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["limits"]["max_body_bytes"], kTestMaxBody);
  EXPECT_EQ(health["limits"]["max_obstacles"], 256);
  EXPECT_EQ(health["limits"]["budget_ms"], 10000);
  EXPECT_EQ(health["limits"]["max_response_numbers"], 250000);
  EXPECT_EQ(health["threads"], 4);
  EXPECT_EQ(health["formats"]["scenario"], codec::kScenarioFormat);
  EXPECT_FALSE(result->has_header("Access-Control-Allow-Origin"));
}

TEST_F(ServerTest, ModelsAreTheCodecCatalogue) {
  const auto result = Get("/api/v1/models");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200);
  EXPECT_EQ(Json::parse(result->body), codec::ModelsToJson());
}

TEST_F(ServerTest, SynthesizeMatchesTheEngineInProcess) {
  const Json scenario = PaperFig();
  const auto result = Synthesize(scenario);
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  EXPECT_EQ(MediaType(result->get_header_value("Content-Type")), "application/json");
  const Json body = Json::parse(result->body);
  EXPECT_EQ(body["format"], codec::kResultFormat);
  EXPECT_EQ(body["stopped"], false);
  ASSERT_EQ(body["runs"].size(), scenario["starts"].size());

  const Scenario decoded = codec::ScenarioFromJson(scenario);
  const Json direct = codec::ResultToJson(decoded, funnelras::Synthesize(decoded));
  EXPECT_EQ(WithoutTiming(body), WithoutTiming(direct));
}

// POST /api/v1/export: the header the exporter writes for the engine's own synthesis, as an
// attachment; wrapped bodies pick the run and the prefix; every refusal names its field.
TEST_F(ServerTest, ExportAnswersTheExportersHeader) {
  const Json scenario = PaperFig();
  const auto result = PostJson("/api/v1/export", scenario.dump());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body.substr(0, 400);
  EXPECT_EQ(MediaType(result->get_header_value("Content-Type")), "text/x-c");
  EXPECT_EQ(result->get_header_value("Content-Disposition"),
            "attachment; filename=\"paper-fig-controller.h\"");
  const Problem problem = codec::ProblemFromJson(scenario);
  const SynthesisResult synthesis = funnelras::Synthesize(problem);
  exporter::ExportOptions options;
  options.source = "POST /api/v1/export";
  EXPECT_EQ(result->body,
            exporter::ExportC(problem, exporter::ChooseRun(synthesis, std::nullopt), options));

  // Few samples, to stay under this server's body limit: the circumvents keep every digit.
  codec::ResultJsonOptions small;
  small.max_samples = 3;
  const Json document = codec::ResultToJson(problem.scenario(), synthesis, small);
  const auto wrapped = PostJson(
      "/api/v1/export",
      Json{{"scenario", scenario}, {"result", document}, {"run", 2}, {"prefix", "robot_"}}.dump());
  ASSERT_TRUE(wrapped);
  ASSERT_EQ(wrapped->status, 200) << wrapped->body.substr(0, 400);
  options.prefix = "robot_";
  EXPECT_EQ(wrapped->body, exporter::ExportC(problem, exporter::ChooseRun(synthesis, 2), options));
}

TEST_F(ServerTest, ExportRefusalsAre422NamingTheField) {
  const Json scenario = PaperFig();
  codec::ResultJsonOptions small;
  small.max_samples = 3;
  Json failed = codec::ResultToJson(codec::ScenarioFromJson(scenario),
                                    funnelras::Synthesize(codec::ScenarioFromJson(scenario)), small);
  failed["runs"][1]["status"] = "failed";
  failed["runs"][1]["reason"] = "made to fail here";
  struct Case {
    Json body;
    std::string pointer, mentions, type;
  };
  const std::vector<Case> cases = {
      {Json{{"scenario", scenario}, {"result", failed}, {"run", 1}}, "/run", "made to fail here",
       "not-exportable"},
      {Json{{"scenario", scenario}, {"run", 3}}, "/run", "no run 3", "not-exportable"},
      {Json{{"scenario", scenario}, {"run", -1}}, "/run", "whole number", "invalid-options"},
      {Json{{"scenario", scenario}, {"prefix", "2fast"}}, "/prefix", "letter", "invalid-options"},
      {Json{{"scenario", scenario}, {"lang", "rust"}}, "/lang", "\"c\"", "invalid-options"},
      {Json{{"scenario", scenario}, {"colour", 1}}, "/colour", "unknown field", "invalid-options"},
      {Json{{"scenario", Json{{"format", "funnel-ras/1"}}}}, "/scenario/model", "",
       "invalid-scenario"},
      {Json{{"scenario", scenario}, {"result", {{"runs", Json::array()}}}}, "/result/runs",
       "3 start", "invalid-scenario"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.body.dump().substr(0, 200));
    const Json problem = ExpectProblem(PostJson("/api/v1/export", c.body.dump()), 422);
    EXPECT_TRUE(MessageMentions(problem, c.pointer, c.mentions)) << problem.dump();
    EXPECT_EQ(problem["type"], "urn:funnelras:problem:" + c.type);
  }
  ExpectProblem(PostJson("/api/v1/export", scenario.dump(), "text/plain"), 415);
}

// A guided run's result posted back: the chain of its legs exported as from the synthesis; a
// damaged leg is a 422 naming its field.
TEST_F(ServerTest, ExportReadsAGuidedResultsLegs) {
  Json scenario = Json::parse(
      ReadText(fs::path(FUNNELRAS_EXAMPLES_DIR).parent_path() / "bench" / "maze-15.json"));
  scenario["params"]["algorithm"]["strategy"] = "guided";
  const Problem problem = codec::ProblemFromJson(scenario);
  const SynthesisResult synthesis = funnelras::Synthesize(problem);
  ASSERT_EQ(synthesis.runs[0].status, RunStatus::kSuccess) << synthesis.runs[0].reason;
  codec::ResultJsonOptions small;
  small.max_samples = 3;
  Json document = codec::ResultToJson(problem.scenario(), synthesis, small);
  ASSERT_GT(document["runs"][0]["legs"].size(), 3u);
  const auto answer =
      PostJson("/api/v1/export", Json{{"scenario", scenario}, {"result", document}}.dump());
  ASSERT_TRUE(answer);
  ASSERT_EQ(answer->status, 200) << answer->body.substr(0, 400);
  exporter::ExportOptions options;
  options.source = "POST /api/v1/export";
  EXPECT_TRUE(answer->body ==
              exporter::ExportC(problem, exporter::ChooseRun(synthesis, std::nullopt), options));
  document["runs"][0]["legs"][3]["t_switch"] = "later";
  const Json problem_json = ExpectProblem(
      PostJson("/api/v1/export", Json{{"scenario", scenario}, {"result", document}}.dump()), 422);
  EXPECT_TRUE(MessageMentions(problem_json, "/result/runs/0/legs/3/t_switch", "finite number"))
      << problem_json.dump();
  const auto health = Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

// The default response cap (--max-response-numbers) is far above what the paper's examples
// write: their answers are the engine's, unthinned.
TEST_F(ServerTest, TheExamplesAreUntouchedByTheResponseCap) {
  for (const char* name : {"paper-fig", "task1", "task2", "task3"}) {
    SCOPED_TRACE(name);
    const Json scenario =
        Json::parse(ReadText(fs::path(FUNNELRAS_EXAMPLES_DIR) / (std::string(name) + ".json")));
    const auto result = Synthesize(scenario);
    ASSERT_TRUE(result);
    ASSERT_EQ(result->status, 200) << result->body.substr(0, 400);
    const Json body = Json::parse(result->body);
    EXPECT_FALSE(body.contains("thinned"));
    const Scenario decoded = codec::ScenarioFromJson(scenario);
    EXPECT_EQ(WithoutTiming(body), WithoutTiming(codec::ResultToJson(
                                       decoded, funnelras::Synthesize(decoded))));
  }
}

TEST_F(ServerTest, JsonWithCharsetIsJson) {
  const auto result =
      PostJson("/api/v1/synthesize", PaperFig().dump(), "application/json; charset=utf-8");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200) << result->body;
}

// The engine checks starts per run, so one bad start does not hide the others: a start in
// an obstacle is a rejected run with its pointer, not a failed request.
TEST_F(ServerTest, StartInsideAnObstacleIsARejectedRun) {
  Json scenario = PaperFig();
  scenario["starts"] = Json::array({Json::array({1.6, 1.0, 0.0}), Json::array({0.5, 0.5, 0.0})});
  const auto result = Synthesize(scenario);
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const Json body = Json::parse(result->body);
  ASSERT_EQ(body["runs"].size(), 2u);
  EXPECT_EQ(body["runs"][0]["status"], "rejected");
  EXPECT_EQ(body["runs"][0]["pointer"], "/starts/0");
  EXPECT_TRUE(body["runs"][0]["reason"].is_string());
  EXPECT_NE(body["runs"][1]["status"], "rejected");
}

TEST_F(ServerTest, UnknownExampleIs404) {
  for (const std::string name :
       {"no-such-example", "paper-fig.json", "..%2f..%2fCMakeLists", "%2e%2e", "paper-fig%00"}) {
    SCOPED_TRACE(name);
    const Json problem = ExpectProblem(Get("/api/v1/examples/" + name), 404);
    EXPECT_EQ(problem["type"], "urn:funnelras:problem:not-found");
  }
}

#ifndef FUNNELRAS_HAVE_RENDER

TEST_F(ServerTest, SnapshotIsASeamAnswering501) {
  const Json problem = ExpectProblem(PostJson("/api/v1/snapshot", PaperFig().dump()), 501);
  EXPECT_EQ(problem["title"], "Renderer not built");
  EXPECT_NE(problem["detail"].get<std::string>().find("renderer not built"), std::string::npos);
}

#else

class SnapshotRouteTest : public ServerTest {
 protected:
  void SetUp() override {
    if (SnapshotStatus() != 200) GTEST_SKIP() << "no off-screen GL context on this machine";
  }

  // A 200 image/png response; returns the decoded image.
  render::Image ExpectPng(const httplib::Result& result) {
    EXPECT_TRUE(result) << httplib::to_string(result.error());
    if (!result) return {};
    EXPECT_EQ(result->status, 200) << result->body.substr(0, 400);
    EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
    const std::string& body = result->body;
    EXPECT_EQ(body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    try {
      return render::DecodePng(std::vector<std::uint8_t>(body.begin(), body.end()));
    } catch (const render::RenderError& e) {
      ADD_FAILURE() << e.what();
      return {};
    }
  }
};

TEST_F(SnapshotRouteTest, AScenarioIsSynthesizedAndDrawnAtTheAskedSize) {
  Json scenario = PaperFig();
  scenario["options"] = {{"width", 320}, {"height", 200}, {"view", "top"}};
  const render::Image image = ExpectPng(PostJson("/api/v1/snapshot", scenario.dump()));
  EXPECT_EQ(image.width, 320);
  EXPECT_EQ(image.height, 200);
  // Not a blank picture: something besides the white background is drawn.
  std::size_t inked = 0;
  for (std::size_t k = 0; k + 3 < image.rgba.size(); k += 4) {
    if (image.rgba[k] < 200 || image.rgba[k + 1] < 200 || image.rgba[k + 2] < 200) ++inked;
  }
  EXPECT_GT(inked, image.rgba.size() / 4 / 20);
}

TEST_F(SnapshotRouteTest, AGivenResultIsDrawnAsItIs) {
  const Json scenario_json = PaperFig();
  const Scenario scenario = codec::ScenarioFromJson(scenario_json);
  codec::ResultJsonOptions thin;
  thin.max_samples = 41;  // keeps the body under the test server's 64 KiB
  const Json result = codec::ResultToJson(scenario, funnelras::Synthesize(scenario), thin);
  const Json body = {{"scenario", scenario_json},
                     {"result", result},
                     {"options", {{"width", 400}, {"height", 300}, {"run", 1}}}};
  ASSERT_LT(body.dump().size(), kTestMaxBody);
  const render::Image image = ExpectPng(PostJson("/api/v1/snapshot", body.dump()));
  EXPECT_EQ(image.width, 400);
  EXPECT_EQ(image.height, 300);
  // Without options the default size.
  const Json plain = {{"scenario", scenario_json}, {"result", result}};
  const render::Image full = ExpectPng(PostJson("/api/v1/snapshot", plain.dump()));
  EXPECT_EQ(full.width, 1024);
  EXPECT_EQ(full.height, 768);
}

TEST_F(SnapshotRouteTest, BadOptionsAndResultsAre422NamingTheField) {
  const Json scenario = PaperFig();
  struct Case {
    Json body;
    std::string pointer;
    std::string mentions;
    std::string type;
  };
  auto wrapped = [&](const Json& options) {
    return Json{{"scenario", scenario}, {"options", options}};
  };
  Json bare = scenario;
  bare["options"] = {{"height", 4097}};
  // A state no pixel can show (found by fuzzing: it mapped to an infinite pixel).
  const Json far_off = {{"status", "failed"},
                        {"trajectory", {{"t", {0.0}}, {"x", {{0.5, -1.7e308, 0.0}}}}},
                        {"funnel", {{"t", {0.0}}, {"lower", {{0.0, 0.0}}}, {"upper", {{5.0, 5.0}}}}}};
  const std::vector<Case> cases = {
      {Json{{"scenario", scenario}, {"result", {{"runs", {far_off}}}}},
       "/result/runs/0/trajectory/x/0/1", "outside the state space", "invalid-scenario"},
      {wrapped({{"width", 5000}}), "/options/width", "4096", "invalid-options"},
      {bare, "/options/height", "4096", "invalid-options"},
      {wrapped({{"width", 0}}), "/options/width", "from 1", "invalid-options"},
      {wrapped({{"width", 2.5}}), "/options/width", "whole number", "invalid-options"},
      {wrapped({{"view", "front"}}), "/options/view", "iso", "invalid-options"},
      {wrapped({{"zoom", 2}}), "/options/zoom", "unknown field", "invalid-options"},
      {wrapped({{"components", {0, 0}}}), "/options/components/1", "differ", "invalid-options"},
      {wrapped({{"components", {0, 2}}}), "/options/components/1", "does not exist",
       "invalid-options"},
      {wrapped({{"run", 3}}), "/options/run", "3 run", "invalid-options"},
      {wrapped({{"elevation", 91}}), "/options/elevation", "-90 to 90", "invalid-options"},
      {Json{{"scenario", scenario}, {"result", {{"runs", {{{"status", "won"}}}}}}},
       "/result/runs/0/status", "success", "invalid-scenario"},
      {Json{{"scenario", scenario}, {"picture", true}}, "/picture", "unknown field",
       "invalid-scenario"},
      {Json{{"scenario", Json{{"format", "funnel-ras/1"}}}}, "/scenario/model", "",
       "invalid-scenario"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.body.dump().substr(0, 200));
    const Json problem = ExpectProblem(PostJson("/api/v1/snapshot", c.body.dump()), 422);
    EXPECT_TRUE(MessageMentions(problem, c.pointer, c.mentions)) << problem.dump();
    EXPECT_EQ(problem["type"], "urn:funnelras:problem:" + c.type);
  }
}

TEST_F(SnapshotRouteTest, WrongMediaTypeAndBadJsonAreProblems) {
  ExpectProblem(PostJson("/api/v1/snapshot", PaperFig().dump(), "text/plain"), 415);
  ExpectProblem(PostJson("/api/v1/snapshot", "{\"scenario\": "), 400);
}

// A budget shorter than any drawing: refused up front, before synthesis, naming the flag.
TEST(SnapshotBudgetTest, APictureThatCannotBeDrawnInTheBudgetIs503NamingTheFlag) {
  if (SnapshotStatus() != 200) GTEST_SKIP() << "no off-screen GL context on this machine";
  ServerOptions options;
  options.limits.budget = std::chrono::milliseconds(1);
  RunningServer running(options);
  auto client = running.Client();
  const auto result = client.Post("/api/v1/snapshot", PaperFig().dump(), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 503) << result->body.substr(0, 400);
  EXPECT_EQ(result->get_header_value("Content-Type"), "application/problem+json");
  const Json problem = Json::parse(result->body);
  EXPECT_EQ(problem["type"], "urn:funnelras:problem:budget-exceeded");
  const std::string detail = problem["detail"].get<std::string>();
  EXPECT_NE(detail.find("--budget-ms"), std::string::npos) << detail;
  EXPECT_NE(detail.find("takes about"), std::string::npos) << detail;  // before synthesis
  const auto problems =
      SchemaProblems("/components/schemas/Problem", problem, running.server().openapi());
  EXPECT_TRUE(problems.empty()) << Join(problems);

  // Work over the limits is that request's problem, before whether it can be drawn in time.
  Json over = PaperFig();
  over["params"]["algorithm"]["horizon"] = 1000.0;
  const auto refused = client.Post("/api/v1/snapshot", over.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 422) << refused->body.substr(0, 400);
  EXPECT_NE(refused->body.find("/params/algorithm/horizon"), std::string::npos) << refused->body;
}

TEST_F(SnapshotRouteTest, ConcurrentSnapshotsEachGetTheirOwnPicture) {
  // One GL context serves every worker; each answer must still be its own size.
  std::vector<std::future<std::pair<int, int>>> answers;
  for (int k = 0; k < 4; ++k) {
    answers.push_back(std::async(std::launch::async, [this, k] {
      Json scenario = PaperFig();
      scenario["options"] = {{"width", 200 + 10 * k}, {"height", 150 + 10 * k}};
      const auto result = PostJson("/api/v1/snapshot", scenario.dump());
      if (!result || result->status != 200) return std::pair{-1, -1};
      const auto image =
          render::DecodePng(std::vector<std::uint8_t>(result->body.begin(), result->body.end()));
      return std::pair{image.width, image.height};
    }));
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(answers[static_cast<std::size_t>(k)].get(), (std::pair{200 + 10 * k, 150 + 10 * k}));
  }
}

#endif

// ---- Bad requests ----

struct BadRequest {
  std::string name;
  std::string body;
  int status;
  std::optional<std::string> pointer;  // an error must carry it (nullopt: not checked)
  std::string mentions = "";           // and its message must contain this
  std::string content_type = "application/json";
};

std::string Edit(const std::function<void(Json&)>& edit) {
  Json scenario = PaperFig();
  edit(scenario);
  return scenario.dump();
}

std::vector<BadRequest> BadRequests() {
  const std::string paper = PaperFig().dump();
  std::string nan_literal = paper;
  nan_literal.replace(nan_literal.find("\"rho0\":1.0"), 10, "\"rho0\":NaN");
  std::string deep(100, '[');
  deep += std::string(100, ']');
  Json many_obstacles = Json::array();
  for (int k = 0; k < 300; ++k) {
    // Appended rather than "o" + to_string(k): GCC 12 warns falsely on that (-Wrestrict).
    std::string id = "o";
    id += std::to_string(k);
    many_obstacles.push_back(
        {{"id", id}, {"shape", "ball"}, {"center", {4.9, 4.9}}, {"radius", 0.01}});
  }
  Json many_starts = Json::array();
  for (int k = 0; k < 17; ++k) many_starts.push_back({0.5, 0.5, 0.0});
  Json long_lower = Json::array();
  for (int k = 0; k < 5000; ++k) long_lower.push_back(0);

  return {
      {"not JSON", "hello", 400, ""},
      {"empty body", "", 400, ""},
      {"truncated JSON", paper.substr(0, paper.size() / 2), 400, ""},
      {"NaN literal", nan_literal, 400, ""},
      {"duplicate key", R"({"name": "a", "name": "b"})", 400, "/name"},
      {"nesting too deep", deep, 400, std::nullopt},
      {"top level array", "[]", 422, ""},
      {"top level string", "\"scenario\"", 422, ""},
      {"unknown top-level field", Edit([](Json& s) { s["colour"] = "red"; }), 422, "/colour"},
      {"unknown nested field", Edit([](Json& s) { s["params"]["funnel"]["rho"] = 1; }), 422,
       "/params/funnel/rho"},
      {"wrong type", Edit([](Json& s) { s["state_space"]["lower"] = "zero"; }), 422,
       "/state_space/lower"},
      {"NaN string", Edit([](Json& s) { s["params"]["funnel"]["rho0"] = "NaN"; }), 422,
       "/params/funnel/rho0"},
      {"Infinity string", Edit([](Json& s) { s["params"]["algorithm"]["horizon"] = "Infinity"; }),
       422, "/params/algorithm/horizon"},
      {"missing model", Edit([](Json& s) { s.erase("model"); }), 422, "/model"},
      {"unknown model kind", Edit([](Json& s) { s["model"]["kind"] = "unicycle"; }), 422,
       "/model/kind"},
      {"start of the wrong size", Edit([](Json& s) {
         s["starts"][0] = {0.5, 0.5};
       }),
       422, "/starts/0"},
      {"no starts", Edit([](Json& s) { s["starts"] = Json::array(); }), 422, "/starts"},
      {"empty target object", Edit([](Json& s) { s["target"] = Json::object(); }), 422,
       "/target/lower"},
      {"empty target box", Edit([](Json& s) {
         s["target"] = {{"lower", {4.0, 0.5}}, {"upper", {4.0, 0.5}}};
       }),
       422, "/target/upper/0"},
      {"target outside X", Edit([](Json& s) {
         s["target"] = {{"lower", {6.0, 0.5}}, {"upper", {6.5, 1.0}}};
       }),
       422, "/target"},
      {"negative radius", Edit([](Json& s) { s["obstacles"][2]["radius"] = -1; }), 422,
       "/obstacles/2/radius"},
      {"unknown shape", Edit([](Json& s) { s["obstacles"][0]["shape"] = "cone"; }), 422,
       "/obstacles/0/shape"},
      {"obstacles not an array", Edit([](Json& s) {
         s["obstacles"] = {{"a", 1}};
       }),
       422, "/obstacles"},
      {"fractional iterations",
       Edit([](Json& s) { s["params"]["algorithm"]["max_iterations"] = 2.5; }), 422,
       "/params/algorithm/max_iterations"},
      {"negative seed", Edit([](Json& s) { s["params"]["algorithm"]["seed"] = -1; }), 422,
       "/params/algorithm/seed"},
      {"negative gain", Edit([](Json& s) { s["params"]["controller"]["gain"] = -2; }), 422,
       "/params/controller/gain"},
      {"huge array", Edit([&](Json& s) { s["state_space"]["lower"] = long_lower; }), 422,
       "/state_space/lower"},
      {"too many obstacles", Edit([&](Json& s) { s["obstacles"] = many_obstacles; }), 422,
       "/obstacles", "--max-obstacles"},
      {"too many starts", Edit([&](Json& s) { s["starts"] = many_starts; }), 422, "/starts",
       "--max-starts"},
      {"horizon over the limit", Edit([](Json& s) { s["params"]["algorithm"]["horizon"] = 500.0; }),
       422, "/params/algorithm/horizon", "--max-horizon"},
      {"iterations over the limit",
       Edit([](Json& s) { s["params"]["algorithm"]["max_iterations"] = 1000; }), 422,
       "/params/algorithm/max_iterations", "--max-iterations"},
      {"restarts over the limit", Edit([](Json& s) { s["params"]["algorithm"]["restarts"] = 100; }),
       422, "/params/algorithm/restarts", "--max-restarts"},
      {"body over the limit", std::string(kTestMaxBody + 1024, ' ') + paper, 413, "", "--max-body"},
      {"text/plain", paper, 415, std::nullopt, "", "text/plain"},
      {"form encoded", paper, 415, std::nullopt, "", "application/x-www-form-urlencoded"},
      {"JSON-ish type", paper, 415, std::nullopt, "", "application/jsonx"},
  };
}

TEST_F(ServerTest, BadRequestsGetProblemsWithPointers) {
  const auto cases = BadRequests();
  ASSERT_GE(cases.size(), 25u);
  for (const auto& bad : cases) {
    SCOPED_TRACE(bad.name);
    const Json problem =
        ExpectProblem(PostJson("/api/v1/synthesize", bad.body, bad.content_type), bad.status);
    if (bad.pointer) {
      EXPECT_TRUE(HasPointer(problem, *bad.pointer))
          << "no error at \"" << *bad.pointer << "\": " << problem.dump();
      if (!bad.mentions.empty()) {
        EXPECT_TRUE(MessageMentions(problem, *bad.pointer, bad.mentions)) << problem.dump();
      }
    }
  }
  // The server is still fine after all of them.
  const auto good = Synthesize(PaperFig());
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 200);
}

TEST_F(ServerTest, MissingContentTypeIs415) {
  const std::string body = PaperFig().dump();
  const std::string response = RawExchange(running_.port(),
                                           "POST /api/v1/synthesize HTTP/1.1\r\nHost: localhost\r\n"
                                           "Connection: close\r\nContent-Length: " +
                                               std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_EQ(RawStatus(response), 415) << response;
  EXPECT_NE(response.find("application/problem+json"), std::string::npos);
}

TEST_F(ServerTest, WrongMethodIs405WithAllow) {
  auto client = running_.Client();
  {
    const auto result = client.Get("/api/v1/synthesize");
    ExpectProblem(result, 405);
    EXPECT_EQ(result->get_header_value("Allow"), "POST");
  }
  {
    const auto result = client.Delete("/api/v1/health");
    ExpectProblem(result, 405);
    EXPECT_EQ(result->get_header_value("Allow"), "GET, HEAD");
  }
  {
    const auto result = client.Put("/api/v1/synthesize", PaperFig().dump(), "application/json");
    ExpectProblem(result, 405);
    EXPECT_EQ(result->get_header_value("Allow"), "POST");
  }
  {
    const auto result = client.Post("/api/v1/examples/paper-fig", "{}", "application/json");
    ExpectProblem(result, 405);
    EXPECT_EQ(result->get_header_value("Allow"), "GET, HEAD");
  }
  ExpectProblem(client.Options("/api/v1/models"), 405);
}

TEST_F(ServerTest, UnknownRouteIs404Problem) {
  for (const std::string path :
       {"/api/v1/nope", "/api/v2/health", "/api/v1/health/extra", "/missing.html"}) {
    SCOPED_TRACE(path);
    const Json problem = ExpectProblem(Get(path), 404);
    EXPECT_NE(problem["detail"].get<std::string>().find(path), std::string::npos);
  }
  ExpectProblem(PostJson("/api/v1/nope", "{}"), 404);
}

TEST_F(ServerTest, MalformedHttpIs400Problem) {
  const std::string response = RawExchange(running_.port(), "GARBAGE\r\n\r\n");
  EXPECT_EQ(RawStatus(response), 400) << response;
  EXPECT_NE(response.find("application/problem+json"), std::string::npos);
}

// ---- Static front-end ----

TEST_F(ServerTest, StaticFilesHaveTheirContentTypes) {
  const std::vector<std::pair<std::string, std::string>> kFiles = {
      {"/", "text/html"},
      {"/index.html", "text/html"},
      {"/app.js", "text/javascript"},
      {"/style.css", "text/css"},
      {"/data.json", "application/json"},
      {"/logo.png", "image/png"},
      {"/icon.svg", "image/svg+xml"},
      {"/sub/", "text/html"},
  };
  for (const auto& [path, type] : kFiles) {
    SCOPED_TRACE(path);
    const auto result = Get(path);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
    EXPECT_EQ(MediaType(result->get_header_value("Content-Type")), type);
    EXPECT_FALSE(result->has_header("Access-Control-Allow-Origin"));
  }
  EXPECT_EQ(Get("/")->body, ReadText(tree_.web() / "index.html"));
  EXPECT_EQ(Get("/app.js")->body, ReadText(tree_.web() / "app.js"));
}

// The README the help page renders, byte for byte and read at each request; without one, a
// 404 that names the flag.
TEST_F(ServerTest, TheReadmeIsServedAsMarkdown) {
  const auto result = Get("/api/v1/readme");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type"), "text/markdown; charset=utf-8");
  EXPECT_EQ(result->body, ReadText(Readme()));
  EXPECT_NE(result->body.find("### The paper's errata"), std::string::npos);

  ServerOptions options;
  options.readme_path = tree_.web() / "no-such-README.md";
  RunningServer without(options);
  auto client = without.Client();
  const auto missing = client.Get("/api/v1/readme");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("--readme FILE"), std::string::npos) << missing->body;
}

TEST_F(ServerTest, StaticFilesCannotEscapeTheWebDirectory) {
  const std::vector<std::string> kPaths = {
      "/../CMakeLists.txt",        "/%2e%2e/CMakeLists.txt",   "/%2E%2E/CMakeLists.txt",
      "/sub/../../CMakeLists.txt", "/%2e%2e%2fCMakeLists.txt", "/sub/%2e%2e/%2e%2e/CMakeLists.txt",
      "/..%5cCMakeLists.txt",      "//../CMakeLists.txt",
  };
  for (const auto& path : kPaths) {
    SCOPED_TRACE(path);
    // As the client sends it...
    const auto result = Get(path);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 404);
    EXPECT_EQ(result->body.find(kSentinel), std::string::npos);
    // ...and byte for byte, with nothing normalized on the way.
    const std::string raw = RawExchange(
        running_.port(), "GET " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
    EXPECT_NE(RawStatus(raw), 200) << raw;
    EXPECT_EQ(raw.find(kSentinel), std::string::npos) << raw;
  }
}

// ---- Bounds on work ----

TEST(ServerBudgetTest, DeadlineExceededReturnsThePartialResultMarkedStopped) {
  ServerOptions options;
  options.examples_dir = FUNNELRAS_EXAMPLES_DIR;
  options.limits.budget = std::chrono::milliseconds(1);
  RunningServer running(options);
  Json scenario = PaperFig();
  // Sixteen starts: more work than a millisecond holds, whatever the machine.
  Json starts = Json::array();
  for (std::size_t k = 0; k < 16; ++k) starts.push_back(scenario["starts"][k % 3]);
  scenario["starts"] = starts;
  const auto begin = Clock::now();
  auto client = running.Client();
  const auto result = client.Post("/api/v1/synthesize", scenario.dump(), "application/json");
  const double seconds = std::chrono::duration<double>(Clock::now() - begin).count();
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const Json body = Json::parse(result->body);
  EXPECT_EQ(body["stopped"], true);
  bool warned = false;
  for (const auto& warning : body["warnings"]) {
    warned = warned || warning.get<std::string>().find("--budget-ms") != std::string::npos;
  }
  EXPECT_TRUE(warned) << body["warnings"].dump();
  EXPECT_LT(seconds, 5.0);
}

// Sixteen starts of dimension 64: each kept sample writes 256 numbers, over the default cap.
// The answer is thinned to a per-run count that fits, says so naming the flag, and still
// validates against the documented Result.
TEST(ServerBudgetTest, TheResponseCapBindsAndIsNamedOnAWideScenario) {
  ServerOptions options;
  options.examples_dir = FUNNELRAS_EXAMPLES_DIR;
  RunningServer running(options);
  constexpr int kDimension = 64;
  Json starts = Json::array();
  for (int k = 0; k < 16; ++k) starts.push_back(std::vector<double>(kDimension, 0.5 + 0.01 * k));
  const Json scenario = {
      {"model", {{"kind", "single_integrator"}, {"dimension", kDimension}}},
      {"state_space", {{"lower", std::vector<double>(kDimension, 0.0)},
                       {"upper", std::vector<double>(kDimension, 4.0)}}},
      {"target", {{"lower", std::vector<double>(kDimension, 3.0)},
                  {"upper", std::vector<double>(kDimension, 3.6)}}},
      {"obstacles", {{{"shape", "ball"}, {"center", std::vector<double>(kDimension, 2.0)},
                      {"radius", 0.4}}}},
      {"starts", starts}};
  auto client = running.Client();
  const auto result = client.Post("/api/v1/synthesize", scenario.dump(), "application/json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body.substr(0, 400);
  const Json body = Json::parse(result->body);
  ASSERT_TRUE(body.contains("thinned")) << result->body.size() << " bytes";
  const std::size_t cap = ServerLimits{}.max_response_numbers;
  EXPECT_EQ(body["thinned"]["max_numbers"], cap);
  const std::size_t samples = body["thinned"]["max_samples"].get<std::size_t>();
  EXPECT_NE(body["thinned"]["reason"].get<std::string>().find("--max-response-numbers"),
            std::string::npos);
  std::size_t numbers = 0;
  for (const auto& run : body["runs"]) {
    const std::size_t kept = run["trajectory"]["t"].size();
    EXPECT_LE(kept, samples);
    for (std::size_t k = 0; k < kept; ++k) {
      numbers += run["trajectory"]["x"][k].size() + run["trajectory"]["u"][k].size() +
                 run["funnel"]["lower"][k].size() + run["funnel"]["upper"][k].size();
    }
  }
  EXPECT_LE(numbers, cap);
  bool warned = false;
  for (const auto& warning : body["warnings"]) {
    warned = warned || warning.get<std::string>().find("--max-response-numbers") != std::string::npos;
  }
  EXPECT_TRUE(warned) << body["warnings"].dump();
  const auto problems =
      SchemaProblems("/components/schemas/Result", body, running.server().openapi());
  EXPECT_TRUE(problems.empty()) << Join(problems);
}

// ---- Concurrency ----

TEST_F(ServerTest, ConcurrentRequestsGetIndependentAnswers) {
  constexpr int kRequests = 8;
  std::vector<Json> scenarios;
  for (int k = 0; k < kRequests; ++k) {
    Json scenario = PaperFig();
    scenario["params"]["controller"]["gain"] = 0.5 + 0.25 * k;
    scenario["params"]["algorithm"]["seed"] = k + 1;
    scenarios.push_back(scenario);
  }
  std::vector<Json> sequential;
  for (const auto& scenario : scenarios) {
    const auto result = Synthesize(scenario);
    ASSERT_TRUE(result);
    ASSERT_EQ(result->status, 200) << result->body;
    sequential.push_back(WithoutTiming(Json::parse(result->body)));
  }
  std::vector<std::future<Json>> parallel;
  for (const auto& scenario : scenarios) {
    parallel.push_back(std::async(std::launch::async, [this, &scenario] {
      const auto result = Synthesize(scenario);
      if (!result || result->status != 200) return Json();
      return WithoutTiming(Json::parse(result->body));
    }));
  }
  for (int k = 0; k < kRequests; ++k) {
    SCOPED_TRACE("gain " +
                 scenarios[static_cast<std::size_t>(k)]["params"]["controller"]["gain"].dump());
    EXPECT_EQ(parallel[static_cast<std::size_t>(k)].get(), sequential[static_cast<std::size_t>(k)]);
  }
  // Different gains give different answers: the comparison above could fail.
  EXPECT_NE(sequential.front(), sequential.back());
}

// A request that never finishes sending holds one worker; the others keep answering.
TEST_F(ServerTest, ASlowRequestDoesNotBlockOthers) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(running_.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const std::string head =
      "POST /api/v1/synthesize HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
      "Content-Length: 1000\r\n\r\n{";
  ASSERT_EQ(send(fd, head.data(), head.size(), MSG_NOSIGNAL), static_cast<ssize_t>(head.size()));
  for (int k = 0; k < 3; ++k) {
    const auto begin = Clock::now();
    const auto result = Get("/api/v1/health");
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - begin).count(), 1.0);
  }
  close(fd);
}

// ---- Log and lifecycle ----

TEST(ServerLogTest, OneLinePerRequestWithStatusAndDuration) {
  std::ostringstream log;
  ServerOptions options;
  options.log = &log;
  {
    RunningServer running(options);
    auto client = running.Client();
    ASSERT_TRUE(client.Get("/api/v1/health"));
    ASSERT_TRUE(client.Get("/api/v1/nope"));
    ASSERT_TRUE(running.StopAndJoin());
  }
  const std::string text = log.str();
  EXPECT_TRUE(std::regex_search(text, std::regex(R"((^|\n)GET /api/v1/health 200 \d+\.\d ms\n)")))
      << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"((^|\n)GET /api/v1/nope 404 \d+\.\d ms\n)")))
      << text;
}

TEST(ServerLifecycleTest, StopBeforeListenAndTwiceIsClean) {
  {
    HttpServer server(ServerOptions{});
    server.BindToAnyPort();
    server.Stop();
    EXPECT_TRUE(server.Listen());  // returns at once: stopped before it began
    server.Stop();
  }
  {
    ServerOptions options;
    options.port = 0;
    HttpServer server(options);
    const int port = server.Start();
    EXPECT_GT(port, 0);
    httplib::Client client("127.0.0.1", port);
    const auto result = client.Get("/api/v1/health");
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
    server.Stop();
    server.Stop();
  }
}

int Serve(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& arg : args) argv.push_back(arg.data());
  return RunServeCommand(static_cast<int>(argv.size()), argv.data());
}

// Flags are checked before anything is bound; a bad one is exit code 2 and a message.
TEST(ServeCommandTest, FlagsAreChecked) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(Serve({"serve", "--help"}), 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("--max-obstacles"), std::string::npos);
  testing::internal::CaptureStderr();
  EXPECT_EQ(Serve({"serve", "--bogus"}), 2);
  EXPECT_EQ(Serve({"serve", "--threads", "1"}), 2);
  EXPECT_EQ(Serve({"serve", "--port", "70000"}), 2);
  EXPECT_EQ(Serve({"serve", "--port"}), 2);
  EXPECT_EQ(Serve({"serve", "--max-body", "12X"}), 2);
  EXPECT_EQ(Serve({"serve", "--max-horizon", "-1"}), 2);
  EXPECT_EQ(Serve({"serve", "--budget-ms=0"}), 2);
  EXPECT_EQ(Serve({"serve", "--max-response-numbers", "0"}), 2);
  EXPECT_EQ(Serve({"serve", "--read-timeout-ms", "0"}), 2);
  EXPECT_EQ(Serve({"serve", "--write-timeout-ms=x"}), 2);
  const std::string errors = testing::internal::GetCapturedStderr();
  EXPECT_NE(errors.find("unknown flag \"--bogus\""), std::string::npos) << errors;
  EXPECT_NE(errors.find("--threads"), std::string::npos) << errors;
}

TEST(ServerLifecycleTest, WithoutAWebDirectoryTheRootSaysSo) {
  RunningServer running(ServerOptions{});
  auto client = running.Client();
  const auto result = client.Get("/");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 404);
  EXPECT_EQ(result->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_NE(result->body.find("--web"), std::string::npos) << result->body;
  // The API does not depend on the front-end.
  const auto health = client.Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST(ServerLifecycleTest, InvalidLimitsAreRejected) {
  ServerOptions options;
  options.limits.max_obstacles = 0;
  EXPECT_THROW(HttpServer{options}, std::invalid_argument);
  options = ServerOptions{};
  options.threads = -1;
  EXPECT_THROW(HttpServer{options}, std::invalid_argument);
  options = ServerOptions{};
  options.read_timeout = std::chrono::milliseconds(0);
  EXPECT_THROW(HttpServer{options}, std::invalid_argument);
}

}  // namespace
}  // namespace funnelras
