// The OpenAPI 3.1 contract of API v1. The static part is written as JSON text because that is
// how readers (and the spec) know it; what the server's configuration or the engine decides
// (the bounds, the model kinds and their parameters) is filled in from the live values, so
// the document cannot drift from what the server enforces. server_test.cpp checks every
// route against it and real responses against its schemas.

#include <string>

#include "funnelras/codec.h"
#include "funnelras/http_server.h"
#include "funnelras/model.h"
#include "funnelras/version.h"

namespace funnelras {
namespace {

using Json = nlohmann::json;

constexpr const char* kDocument = R"json({
  "openapi": "3.1.0",
  "jsonSchemaDialect": "https://json-schema.org/draft/2020-12/schema",
  "info": {
    "title": "FunnelRAS API",
    "summary": "Funnel-based reach-avoid-stay controller synthesis over HTTP.",
    "description": "Send a scenario (arena, model, starts, gains); get back, per start, the closed-form controller Algorithm 1 found (its circumvents), the closed-loop trajectory, the input and the funnel bounds. Every error is application/problem+json (RFC 9457) whose errors list names the JSON pointer of each bad field. Each request is bounded (body size, obstacles, starts, horizon, iterations, restarts, wall-clock budget); a bound hit is a 4xx naming the bound and the flag that sets it. A request whose Host is not a name this server answers to gets 421 (and one without Host, in HTTP/1.1, 400): a page on a name rebound to this machine cannot reach it. Syntheses and renders run in a few CPU slots; a request that finds them busy past --queue-wait-ms gets 503 with Retry-After. API answers carry Cache-Control: no-store and ignore Range.",
    "license": { "name": "see the project's README" }
  },
  "servers": [ { "url": "http://127.0.0.1:8080", "description": "funnelras serve (defaults)" } ],
  "paths": {
    "/": {
      "get": {
        "operationId": "frontEnd",
        "summary": "The browser front-end (index.html of --web DIR)",
        "description": "Static files of the web directory are served below / with their content types (text/html, text/javascript, text/css, application/json, image/png, image/svg+xml). Nothing outside the web directory is ever served.",
        "responses": {
          "200": { "description": "index.html",
                   "content": { "text/html": { "schema": { "type": "string" } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/health": {
      "get": {
        "operationId": "health",
        "summary": "Liveness, version, formats and the bounds this server enforces",
        "responses": {
          "200": { "description": "The server is up",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Health" } } } },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/readme": {
      "get": {
        "operationId": "readme",
        "summary": "The project's README as Markdown (--readme FILE)",
        "description": "The studio's help page (help.html) renders it; the messages that cite a README section link there. Read at each request.",
        "responses": {
          "200": { "description": "README.md",
                   "content": { "text/markdown": { "schema": { "type": "string" } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/openapi.json": {
      "get": {
        "operationId": "openapi",
        "summary": "This document",
        "responses": {
          "200": { "description": "The OpenAPI 3.1 document",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/OpenApiDocument" } } } },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/models": {
      "get": {
        "operationId": "models",
        "summary": "The model kinds: state size, constrained components, parameters",
        "responses": {
          "200": { "description": "The model catalogue",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Models" } } } },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/params": {
      "get": {
        "operationId": "params",
        "summary": "The scenario's params, one row per field: pointer, default, valid range (as the field's JSON Schema), unit, meaning, and the studio's label and slider",
        "responses": {
          "200": { "description": "The parameter table (components/schemas/Params is made from it)",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/ParamTable" } } } },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/bounds": {
      "post": {
        "operationId": "bounds",
        "summary": "The parameters whose valid range this scenario's arena sets (ρ∞ below the target's bound, μ below the room beside the obstacles): the studio's sliders stop there",
        "description": "The arena must be valid (a 422 names what is not); the parameters need not be: the bounds are the arena's, whatever the values asked. Validation refuses a value at or above a bound with the same numbers and a fix.",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "$ref": "#/components/schemas/Scenario" } } }
        },
        "responses": {
          "200": { "description": "The bounds",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/ArenaBounds" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/examples": {
      "get": {
        "operationId": "listExamples",
        "summary": "The example scenarios (the paper's cases) in the examples directory",
        "responses": {
          "200": { "description": "Examples by name",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/ExampleList" } } } },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/examples/{name}": {
      "get": {
        "operationId": "getExample",
        "summary": "One example scenario, as stored",
        "parameters": [ {
          "name": "name", "in": "path", "required": true,
          "description": "The example's name (its file name without .json)",
          "schema": { "type": "string", "pattern": "^[A-Za-z0-9_-]{1,128}$" }
        } ],
        "responses": {
          "200": { "description": "The scenario",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Scenario" } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/synthesize": {
      "post": {
        "operationId": "synthesize",
        "summary": "Run Algorithm 1 for every start of a scenario",
        "description": "A start that cannot be used (outside X, inside an obstacle) does not fail the request: its run comes back with status rejected and the pointer of the start. The wall-clock budget (--budget-ms) covers the whole answer, counted from when the request's handler begins: synthesis is stopped in time to leave a tenth of it (at most 200 ms) for encoding, and a synthesis cut short returns 200 with the partial result, stopped true and a warning. An answer whose trajectories and funnels would hold more numbers than --max-response-numbers has its runs thinned to fewer samples, and says so in thinned and a warning. A request whose Accept header names application/x-ndjson is answered as a stream (funnel-ras-result-stream/1, one JSON document a line, each line sent once its part is final, so the first run can be drawn before the last is computed): a first line {format, result: {format, name}, runs: N}, then {index: k, run} for k = 0 … N − 1 in start order, each run exactly as the plain answer writes it, then {end: {stopped, thinned?, timing, warnings}}; head.result's members, the runs and end's members make the plain answer's document. The stream shares the response cap out evenly (--max-response-numbers / N a run), so where the cap binds a run may be thinned more than in the plain answer, and thinned says so. Everything refused is refused before the first line, as the plain answer's problem; an error after it ends the stream with a line {problem}. A client that accepts gzip gets each line compressed and flushed on its own, unless it is on the server's machine (a loopback address) and the server was not started with --gzip-loopback: then every answer, streamed or plain, is sent uncompressed. A client that closes the connection stops its synthesis.",
        "parameters": [ {
          "name": "max_samples", "in": "query", "required": false,
          "description": "The samples a run keeps for the input plots (its time range cut into (max_samples − 1) / 2 buckets, each keeping its first sample and its largest input), besides those the error-bounded thinning keeps for the path: a page asks for about as many as it has pixels. A bad value is a 400 (invalid-parameter) naming max_samples.",
          "schema": { "type": "integer", "minimum": 3, "maximum": 2000, "default": 2000 }
        }, {
          "name": "tolerance", "in": "query", "required": false,
          "description": "How far the polyline through the written samples may stray from the continuous path, in the state space's units (default: a quarter of the default clearance, 2.5e-4 of the state space's longest side, so a drawn path never crosses an obstacle the run clears): a page asks for about half a pixel. Each run's trajectory.tolerance states the bound it keeps. A bad value is a 400 (invalid-parameter) naming tolerance.",
          "schema": { "type": "number", "exclusiveMinimum": 0 }
        }, {
          "name": "budget_ms", "in": "query", "required": false,
          "description": "A wall-clock budget for this request shorter than the server's (--budget-ms, which still bounds it), counted and shared as that one is; a synthesis it cuts short is the partial result, stopped true, with a warning naming budget_ms. The studio asks for about a second on each edit, so every edit is answered within it, and asks again without it when a run was stopped. A bad value is a 400 (invalid-parameter) naming budget_ms.",
          "schema": { "type": "integer", "minimum": 1, "maximum": 3600000 }
        }, {
          "name": "FunnelRAS-Session", "in": "header", "required": false,
          "description": "Names the page's session: a request that names one supersedes the synthesis of that session still in hand, which stops at once and answers what it has (stopped true, with a warning naming FunnelRAS-Session). The studio sends one per page load, so a stale edit's work ends the moment the next edit's request arrives. A bad value, or the header twice, is a 400 (invalid-header) naming it.",
          "schema": { "type": "string", "pattern": "^[A-Za-z0-9._~-]{1,64}$" }
        } ],
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "$ref": "#/components/schemas/Scenario" } } }
        },
        "responses": {
          "200": { "description": "The result, one run per start; as a stream of lines (application/x-ndjson, each line one ResultStreamLine) when the request accepts it",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Result" } },
                                "application/x-ndjson": {
                     "schema": { "$ref": "#/components/schemas/ResultStreamLine" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "500": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/snapshot": {
      "post": {
        "operationId": "snapshot",
        "summary": "Render the 3-D funnel tube of a scenario to PNG",
        "description": "Draws the funnel tube in (x_i, x_j, t) with the time axis vertical (the paper's 3-D figure): obstacles and the target as prisms along t, the funnel box [γL, γU] of each run as a translucent tube, each run's trajectory in its own colour (a failed run dashed, its end crossed in red), axes and a legend. The body is a scenario (synthesized first, under the same bounds and budget as /api/v1/synthesize), or {scenario, result} to draw a result as it is; either form takes an optional options object. Rendering is off-screen (OSMesa or EGL surfaceless) and serialised on one GL context. The drawing and its PNG are inside the request's wall-clock budget (--budget-ms): synthesis leaves the time this renderer's draws of that size have taken, and a picture that cannot be drawn within the budget (too little left before synthesis, or the budget ran out waiting for the context) is refused with 503 (budget-exceeded) naming --budget-ms. A build without the renderer answers 501 (renderer-not-built); a server that cannot create a GL context answers 503 (renderer-unavailable).",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "anyOf": [
              { "$ref": "#/components/schemas/Scenario" },
              { "type": "object", "required": ["scenario"], "additionalProperties": false,
                "properties": { "scenario": { "$ref": "#/components/schemas/Scenario" },
                                "result": { "$ref": "#/components/schemas/Result" },
                                "options": { "$ref": "#/components/schemas/SnapshotOptions" } } } ] } } }
        },
        "responses": {
          "200": { "description": "The snapshot, width × height pixels, 8-bit RGBA",
                   "content": { "image/png": { "schema": { "type": "string", "contentMediaType": "image/png" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "500": { "$ref": "#/components/responses/Problem" },
          "501": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/map": {
      "post": {
        "operationId": "startMap",
        "summary": "Start a where-it-works map as a background job: Algorithm 1 from every cell centre of an N × N grid",
        "description": "The job runs on one CPU slot, one job at a time (a few may queue; a full queue is a 503 with Retry-After), so syntheses keep the other slots. Poll the job's URL for its progress; its result is the map (funnel-ras-map/1), the document `funnelras map SCENARIO --grid N --components i,j --cell-budget-ms B` writes. The other state components come from the scenario's first start; cells inside an obstacle come back rejected.",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "$ref": "#/components/schemas/MapRequest" } } }
        },
        "responses": {
          "202": { "description": "The job, queued or running; Location is its URL",
                   "headers": { "Location": { "schema": { "type": "string" } } },
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Job" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/robustness": {
      "post": {
        "operationId": "startRobustness",
        "summary": "Start a robustness study as a background job: each start's controller held fixed and simulated N times under seeded perturbations",
        "description": "The controllers are the successful runs of `result` (a funnel-ras-result/1 document of this scenario, read as /api/v1/export reads it), or, without one, synthesized once in the job under the request budget. Run r of start s draws its disturbance, noise, gain error and start from splitmix64 of (seed, s, r), so the result is the document `funnelras robustness SCENARIO --runs N --seed S ...` writes (funnel-ras-robustness/1) and any run can be replayed: with `replay` instead of `runs` the job runs that one run and its result holds its trajectory (RobustnessReplay). The job runs on one CPU slot, queued like a map job.",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "$ref": "#/components/schemas/RobustnessRequest" } } }
        },
        "responses": {
          "202": { "description": "The job, queued or running; Location is its URL",
                   "headers": { "Location": { "schema": { "type": "string" } } },
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Job" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/jobs/{id}": {
      "get": {
        "operationId": "getJob",
        "summary": "A job's state and progress (cells done of total, elapsed and estimated time left)",
        "parameters": [ { "name": "id", "in": "path", "required": true, "schema": { "type": "string" } } ],
        "responses": {
          "200": { "description": "The job",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Job" } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/jobs/{id}/result": {
      "get": {
        "operationId": "getJobResult",
        "summary": "A finished job's result: for a map job the map (funnel-ras-map/1), for a robustness job the study (funnel-ras-robustness/1) or the replayed run; a cancelled job's cells or runs not done are not_attempted",
        "parameters": [ { "name": "id", "in": "path", "required": true, "schema": { "type": "string" } } ],
        "responses": {
          "200": { "description": "The result",
                   "content": { "application/json": {
                     "schema": { "oneOf": [
                       { "$ref": "#/components/schemas/Map" },
                       { "$ref": "#/components/schemas/Robustness" },
                       { "$ref": "#/components/schemas/RobustnessReplay" } ] } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "409": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/jobs/{id}/cancel": {
      "post": {
        "operationId": "cancelJob",
        "summary": "Stop a job: a running one keeps what it has done (its result then holds it), a queued one never starts",
        "parameters": [ { "name": "id", "in": "path", "required": true, "schema": { "type": "string" } } ],
        "responses": {
          "202": { "description": "The job, as it is when the cancel was asked",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Job" } } } },
          "404": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/export": {
      "post": {
        "operationId": "exportController",
        "summary": "One run's controller as a dependency-free C99 header",
        "description": "The closed-form controller of one run (its reach funnel, circumvents, adaptive α and the model's input map u = −gᵀ(g gᵀ)⁻¹ v) as one C99 header that needs only <math.h>, allocates nothing and holds the run's data as static const: a state struct holding α, init, control(state, t, x, u), step(state, t, x, dt) advancing α (adaptive TR-BDF2), funnel(state, t, lower, upper) and funnel_violated(state, t, x) for run-time monitors; define FUNNELRAS_FLOAT32 for float arithmetic, <PREFIX>USER_INVERSE to supply the input map of another model. The body is a scenario (synthesized first, under the same bounds and budget as /api/v1/synthesize; the first run that succeeded is exported), or {scenario, result?, run?, prefix?, lang?}: result exports a run of that result document (its circumvents, every digit), run picks the run, prefix (a C identifier, default funnelras_) prefixes every symbol. Only a run that succeeded (verified) is exported: another is a 422 not-exportable naming /run (or the whole body when no run succeeded), with the run's status and reason.",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "anyOf": [
              { "$ref": "#/components/schemas/Scenario" },
              { "type": "object", "required": ["scenario"], "additionalProperties": false,
                "properties": { "scenario": { "$ref": "#/components/schemas/Scenario" },
                                "result": { "$ref": "#/components/schemas/Result" },
                                "run": { "type": "integer", "minimum": 0, "description": "the run to export; default the first that succeeded" },
                                "prefix": { "type": "string", "pattern": "^[A-Za-z_][A-Za-z0-9_]{0,31}$", "default": "funnelras_", "description": "prefix of every symbol (macros in upper case); a leading __ or _ and a capital are refused" },
                                "lang": { "const": "c", "default": "c" } } } ] } } }
        },
        "responses": {
          "200": { "description": "The header, as an attachment (Content-Disposition names <scenario>-controller.h)",
                   "headers": { "Content-Disposition": { "schema": { "type": "string" } } },
                   "content": { "text/x-c": { "schema": { "type": "string", "contentMediaType": "text/x-c" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "500": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    },
    "/api/v1/iterations": {
      "post": {
        "operationId": "inspectIterations",
        "summary": "Each iteration of one run: its log entry with the closed loop it simulated (trajectory, input, funnel)",
        "description": "The body is a scenario (run 0) or {scenario, run?}. Algorithm 1 runs again for the start `run` alone (synthesis is deterministic and a run depends only on its start, so its log is the one the result of /api/v1/synthesize holds), keeping every iteration's trajectory: iteration k is the closed loop with the circumvents in place when it was simulated, and its hit, choice and outcome say which circumvent it then added. Under the same bounds, budget and CPU slots as /api/v1/synthesize; the samples are thinned as a result's are (the response cap counts all iterations together). A run cut short by the budget answers the iterations it reached, with stopped true and a warning.",
        "requestBody": {
          "required": true,
          "content": { "application/json": {
            "schema": { "anyOf": [
              { "$ref": "#/components/schemas/Scenario" },
              { "type": "object", "required": ["scenario"], "additionalProperties": false,
                "properties": { "scenario": { "$ref": "#/components/schemas/Scenario" },
                                "run": { "type": "integer", "minimum": 0, "default": 0, "description": "the run (the start's index) to inspect" } } } ] } } }
        },
        "responses": {
          "200": { "description": "The run's iterations",
                   "content": { "application/json": {
                     "schema": { "$ref": "#/components/schemas/Iterations" } } } },
          "400": { "$ref": "#/components/responses/Problem" },
          "411": { "$ref": "#/components/responses/Problem" },
          "413": { "$ref": "#/components/responses/Problem" },
          "415": { "$ref": "#/components/responses/Problem" },
          "431": { "$ref": "#/components/responses/Problem" },
          "422": { "$ref": "#/components/responses/Problem" },
          "500": { "$ref": "#/components/responses/Problem" },
          "503": { "$ref": "#/components/responses/Problem" },
          "default": { "$ref": "#/components/responses/Problem" }
        }
      }
    }
  }
})json";

// The components (responses and schemas), a text of their own: one literal would pass the
// 65,536 characters a compiler must accept.
constexpr const char* kComponents = R"json({
    "responses": {
      "Problem": {
        "description": "An error (RFC 9457). 400 malformed JSON; 404 no such route, example or job; 405 wrong method (with an Allow header); 411 a chunked body (send Content-Length); 413 body over --max-body; 415 not application/json; 431 more than 100 header fields; 400 a bad query parameter (invalid-parameter, naming it); 409 a job not finished, or failed; 422 invalid scenario or options, or a bound exceeded; 500 internal error; 501 not in this build; 503 no off-screen GL context on this server, every CPU slot busy, or the job queue full.",
        "content": { "application/problem+json": {
          "schema": { "$ref": "#/components/schemas/Problem" } } }
      }
    },
    "schemas": {
      "MapRequest": {
        "type": "object",
        "additionalProperties": false,
        "required": ["scenario", "grid"],
        "properties": {
          "scenario": { "$ref": "#/components/schemas/Scenario" },
          "grid": { "type": "integer", "minimum": 1, "maximum": 100, "description": "N: an N × N grid of cells over the two components' ranges in the state space" },
          "components": { "type": "array", "minItems": 2, "maxItems": 2, "items": { "type": "integer", "minimum": 0 }, "default": [0, 1], "description": "the two constrained components the grid spans, from 0 (distinct)" },
          "cell_budget_ms": { "type": "integer", "minimum": 1, "maximum": 2000, "default": 250, "description": "each cell's synthesis stops after this long (the cell is then stopped)" }
        }
      },
      "Job": {
        "type": "object",
        "additionalProperties": false,
        "required": ["id", "kind", "state", "done", "total", "url"],
        "properties": {
          "id": { "type": "string" },
          "kind": { "enum": ["map", "robustness"] },
          "state": { "enum": ["queued", "running", "done", "cancelled", "failed"] },
          "done": { "type": "integer", "minimum": 0, "description": "cells (map) or runs (robustness) done" },
          "total": { "type": "integer", "minimum": 0, "description": "cells or runs to do" },
          "url": { "type": "string", "description": "this job: GET for its state, /result for its result, POST /cancel to stop it" },
          "elapsed_s": { "type": "number", "description": "since it started (to its end once finished)" },
          "eta_s": { "type": "number", "description": "estimated time left, while running" },
          "result_url": { "type": "string", "description": "once done or cancelled" },
          "error": { "type": "string", "description": "why it failed" }
        }
      },
      "Map": {
        "type": "object",
        "additionalProperties": false,
        "description": "Map format v1 (funnelras map; README.md, Where it works: maps): Algorithm 1 from every cell centre of an n x n grid. Cells are row-major from the lower corner, the column along grid.components[0]; a shard file holds the cells index, index + count, ... only.",
        "required": ["format", "scenario", "grid", "base_state", "options", "counts", "cells"],
        "properties": {
          "format": { "const": "funnel-ras-map/1" },
          "scenario": { "type": "object", "additionalProperties": false, "required": ["name", "digest"],
            "properties": { "name": { "type": "string" },
                            "digest": { "type": "string", "pattern": "^fnv1a64:[0-9a-f]{16}$", "description": "FNV-1a of the scenario as the codec writes it" } } },
          "grid": { "type": "object", "additionalProperties": false, "required": ["components", "n", "lower", "upper"],
            "properties": { "components": { "type": "array", "items": { "type": "integer", "minimum": 0 }, "minItems": 2, "maxItems": 2 },
                            "n": { "type": "integer", "minimum": 1 },
                            "lower": { "type": "array", "items": { "type": "number" }, "minItems": 2, "maxItems": 2 },
                            "upper": { "type": "array", "items": { "type": "number" }, "minItems": 2, "maxItems": 2 } } },
          "base_state": { "type": "array", "items": { "type": "number" }, "description": "the first start: the state components off the grid" },
          "options": { "type": "object", "additionalProperties": false, "required": ["cell_budget_ms"],
            "properties": { "cell_budget_ms": { "type": "integer", "minimum": 1 } } },
          "shard": { "type": "object", "additionalProperties": false, "required": ["index", "count"],
            "properties": { "index": { "type": "integer", "minimum": 0 }, "count": { "type": "integer", "minimum": 2 } } },
          "counts": { "type": "object", "additionalProperties": false,
            "required": ["success", "failed", "stopped", "rejected", "no_path", "not_attempted"],
            "properties": { "success": { "type": "integer", "minimum": 0 }, "failed": { "type": "integer", "minimum": 0 },
                            "stopped": { "type": "integer", "minimum": 0 }, "rejected": { "type": "integer", "minimum": 0 },
                            "no_path": { "type": "integer", "minimum": 0 },
                            "not_attempted": { "type": "integer", "minimum": 0 } } },
          "cells": { "type": "array", "items": { "$ref": "#/components/schemas/MapCell" } }
        }
      },
      "MapCell": {
        "type": "object",
        "additionalProperties": false,
        "required": ["status"],
        "properties": {
          "status": { "enum": ["success", "failed", "stopped", "rejected", "no_path", "not_attempted"] },
          "reason": { "type": "string", "description": "rejected: why the centre is not a usable start; no_path (the guided strategy): why the guide found no way to the target" },
          "iterations": { "type": "integer", "minimum": 0 },
          "reach_time": { "type": "number" },
          "clearance": { "type": "number" },
          "max_input": { "type": "number", "minimum": 0 }
        }
      },
      "RobustnessRequest": {
        "type": "object",
        "additionalProperties": false,
        "required": ["scenario"],
        "description": "Either runs (a study) or replay (one run of a study, by its seed).",
        "properties": {
          "scenario": { "$ref": "#/components/schemas/Scenario" },
          "result": { "$ref": "#/components/schemas/Result" },
          "runs": { "type": "integer", "minimum": 1, "maximum": 10000, "description": "N perturbed runs per start; runs × starts at most 40000" },
          "seed": { "oneOf": [ { "type": "integer", "minimum": 0 }, { "type": "string", "pattern": "^[0-9]+$" } ], "default": 1, "description": "the study's seed (64 bits: decimal digits as a string for more than 53)" },
          "perturbations": { "$ref": "#/components/schemas/Perturbations" },
          "to_horizon": { "type": "boolean", "default": false, "description": "simulate every run to the horizon (by default a run without measurement noise ends once certified)" },
          "replay": { "type": "object", "additionalProperties": false, "required": ["seed"],
            "properties": { "start": { "type": "integer", "minimum": 0, "default": 0 },
                            "seed": { "oneOf": [ { "type": "integer", "minimum": 0 }, { "type": "string", "pattern": "^[0-9]+$" } ], "description": "a run's seed, as the study writes it (a summary's worst.seed)" } } }
        }
      },
      "Perturbations": {
        "type": "object",
        "additionalProperties": false,
        "properties": {
          "disturbance": { "type": "number", "minimum": 0, "default": 0, "description": "D: a smooth random additive disturbance, |d_i(t)| <= D on every state component" },
          "noise": { "type": "number", "minimum": 0, "default": 0, "description": "σ: Gaussian measurement noise on every state component, held over noise_hold" },
          "noise_hold": { "type": "number", "exclusiveMinimum": 0, "default": 0.02, "description": "s: the noise is redrawn this often" },
          "gain_error": { "type": "number", "minimum": 0, "exclusiveMaximum": 1, "default": 0, "description": "E: the plant's g is (1 + e) g, e uniform in [-E, E] per run" },
          "start_error": { "type": "number", "minimum": 0, "default": 0, "description": "R: the start uniform in the box of half-side R around it (constrained components)" }
        }
      },
      "RobustnessHeader": {
        "type": "object",
        "required": ["format", "scenario", "controller", "study"],
        "properties": {
          "format": { "const": "funnel-ras-robustness/1" },
          "scenario": { "type": "object", "additionalProperties": false, "required": ["name", "digest"],
            "properties": { "name": { "type": "string" },
                            "digest": { "type": "string", "pattern": "^fnv1a64:[0-9a-f]{16}$" } } },
          "controller": { "type": "object", "additionalProperties": false, "required": ["source"],
            "properties": { "source": { "enum": ["result", "synthesized"] } } },
          "study": { "type": "object", "additionalProperties": false, "required": ["seed", "horizon", "perturbations", "integration"],
            "properties": {
              "runs": { "type": "integer", "minimum": 1, "description": "per start (absent in a replay)" },
              "seed": { "type": "string", "pattern": "^[0-9]+$" },
              "horizon": { "type": "number" },
              "perturbations": { "$ref": "#/components/schemas/Perturbations" },
              "integration": { "type": "object", "additionalProperties": false,
                "required": ["method", "rel_tol", "abs_tol", "max_step", "max_steps", "stop_when_certified"],
                "properties": { "method": { "const": "dopri5" }, "rel_tol": { "type": "number" }, "abs_tol": { "type": "number" },
                                "max_step": { "type": "number" }, "max_steps": { "type": "integer" },
                                "stop_when_certified": { "type": "boolean" } } } } },
          "shard": { "type": "object", "additionalProperties": false, "required": ["index", "count"],
            "properties": { "index": { "type": "integer", "minimum": 0 }, "count": { "type": "integer", "minimum": 2 } } }
        }
      },
      "Robustness": {
        "description": "Robustness format v1 (funnelras robustness; README.md, How robust: perturbed runs): per start its summary, then every run in (start, run) order.",
        "allOf": [ { "$ref": "#/components/schemas/RobustnessHeader" } ],
        "unevaluatedProperties": false,
        "required": ["starts", "runs"],
        "properties": {
          "starts": { "type": "array", "items": { "$ref": "#/components/schemas/RobustnessStart" } },
          "runs": { "type": "array", "items": { "$ref": "#/components/schemas/RobustnessRun" } }
        }
      },
      "RobustnessReplay": {
        "description": "One run of a study replayed from its seed, with its trajectory (the true state x, the measured state, the input u and the funnel's bounds).",
        "allOf": [ { "$ref": "#/components/schemas/RobustnessHeader" } ],
        "unevaluatedProperties": false,
        "required": ["replay", "trajectory"],
        "properties": {
          "replay": { "$ref": "#/components/schemas/RobustnessRun" },
          "trajectory": { "type": "array", "items": { "type": "object", "additionalProperties": false,
            "required": ["t", "x", "measured", "u", "lower", "upper"],
            "properties": { "t": { "type": "number" },
                            "x": { "type": "array", "items": { "type": "number" } },
                            "measured": { "type": "array", "items": { "type": "number" } },
                            "u": { "type": "array", "items": { "type": "number" } },
                            "lower": { "type": "array", "items": { "type": "number" } },
                            "upper": { "type": "array", "items": { "type": "number" } } } } }
        }
      },
      "RobustnessStart": {
        "type": "object",
        "additionalProperties": false,
        "required": ["index", "start"],
        "properties": {
          "index": { "type": "integer", "minimum": 0 },
          "start": { "type": "array", "items": { "type": "number" } },
          "circumvents": { "type": "integer", "minimum": 0, "description": "the size of the controller perturbed" },
          "skipped": { "type": "string", "description": "why this start has no controller to perturb" },
          "summary": { "type": "object", "additionalProperties": false,
            "required": ["runs", "attempted", "success", "success_rate", "wilson95", "failures", "reach_time", "clearance", "max_input", "worst"],
            "properties": {
              "runs": { "type": "integer", "minimum": 0 },
              "attempted": { "type": "integer", "minimum": 0 },
              "success": { "type": "integer", "minimum": 0 },
              "success_rate": { "type": ["number", "null"], "minimum": 0, "maximum": 1 },
              "wilson95": { "type": "array", "items": { "type": "number", "minimum": 0, "maximum": 1 }, "minItems": 2, "maxItems": 2, "description": "Wilson 95% interval of the success rate" },
              "failures": { "type": "object", "propertyNames": { "enum": ["start", "left_funnel", "collision", "left_state_space", "not_in_target", "numerical"] },
                            "additionalProperties": { "type": "integer", "minimum": 1 } },
              "reach_time": { "$ref": "#/components/schemas/Distribution" },
              "clearance": { "$ref": "#/components/schemas/Distribution" },
              "max_input": { "$ref": "#/components/schemas/Distribution" },
              "worst": { "oneOf": [ { "type": "null" }, { "allOf": [ { "$ref": "#/components/schemas/RobustnessRun" } ],
                "required": ["why", "replay"],
                "properties": { "why": { "enum": ["the first failed run", "the lowest clearance"] }, "replay": { "type": "string" } } } ] } } }
        }
      },
      "Distribution": {
        "type": ["object", "null"],
        "additionalProperties": false,
        "required": ["count", "quantiles", "histogram"],
        "properties": {
          "count": { "type": "integer", "minimum": 1 },
          "quantiles": { "type": "object", "additionalProperties": false,
            "required": ["min", "p05", "p25", "median", "p75", "p95", "max"],
            "properties": { "min": { "type": "number" }, "p05": { "type": "number" }, "p25": { "type": "number" },
                            "median": { "type": "number" }, "p75": { "type": "number" }, "p95": { "type": "number" },
                            "max": { "type": "number" } } },
          "histogram": { "type": "object", "additionalProperties": false, "required": ["edges", "counts"],
            "properties": { "edges": { "type": "array", "items": { "type": "number" } },
                            "counts": { "type": "array", "items": { "type": "integer", "minimum": 0 } } } }
        }
      },
      "RobustnessRun": {
        "type": "object",
        "required": ["start", "seed", "status"],
        "properties": {
          "start": { "type": "integer", "minimum": 0 },
          "run": { "type": "integer", "minimum": 0 },
          "seed": { "type": "string", "pattern": "^[0-9]+$", "description": "replays the run (decimal: 64 bits do not fit a JavaScript number)" },
          "status": { "enum": ["success", "failed", "not_attempted"] },
          "failure": { "enum": ["start", "left_funnel", "collision", "left_state_space", "not_in_target", "numerical"] },
          "reason": { "type": "string" },
          "end": { "enum": ["certified", "horizon"] },
          "end_time": { "type": "number" },
          "steps": { "type": "integer", "minimum": 0 },
          "reach_time": { "type": "number" },
          "clearance": { "type": "number" },
          "max_input": { "type": "number", "minimum": 0 },
          "initial": { "type": "array", "items": { "type": "number" } },
          "gain_error": { "type": "number" }
        }
      },
      "SnapshotOptions": {
        "type": "object",
        "additionalProperties": false,
        "description": "How to draw a snapshot; every field optional. A value out of range is a 422 whose error names /options/<field>.",
        "properties": {
          "width": { "type": "integer", "minimum": 1, "maximum": 4096, "default": 1024 },
          "height": { "type": "integer", "minimum": 1, "maximum": 4096, "default": 768 },
          "view": { "enum": ["iso", "top", "side"], "default": "iso", "description": "camera preset: iso (azimuth -60, elevation 25), top (-90, 90), side (-90, 0)" },
          "azimuth": { "type": "number", "description": "degrees about the t axis from the x_i axis towards x_j; overrides the view's" },
          "elevation": { "type": "number", "minimum": -90, "maximum": 90, "description": "degrees above the (x_i, x_j) plane; overrides the view's" },
          "run": { "type": ["integer", "null"], "minimum": 0, "description": "the one run to draw (index into the result's runs); every run when absent or null" },
          "components": { "type": "array", "items": { "type": "integer", "minimum": 0 }, "minItems": 2, "maxItems": 2, "default": [0, 1], "description": "the two constrained components drawn as the horizontal axes" }
        }
      },
      "Problem": {
        "type": "object",
        "required": ["type", "title", "status", "detail", "errors"],
        "properties": {
          "type": { "type": "string", "description": "urn:funnelras:problem:<kind>, e.g. invalid-scenario, limit-exceeded, invalid-json, invalid-parameter, not-found, method-not-allowed, unsupported-media-type, body-too-large, internal-error, invalid-options, invalid-result, not-exportable, render-failed, renderer-not-built, renderer-unavailable" },
          "title": { "type": "string" },
          "status": { "type": "integer", "minimum": 400, "maximum": 599 },
          "detail": { "type": "string" },
          "errors": { "type": "array", "items": { "$ref": "#/components/schemas/FieldError" } }
        }
      },
      "ArenaBounds": {
        "type": "object", "required": ["bounds"], "additionalProperties": false,
        "properties": {
          "bounds": { "type": "array", "items": {
            "type": "object", "required": ["pointer", "below", "why", "see"], "additionalProperties": false,
            "properties": {
              "pointer": { "type": "string", "description": "the parameter, e.g. /params/funnel/rho_inf" },
              "below": { "type": "number", "description": "a valid value lies strictly below it" },
              "fix": { "type": "number", "description": "a round value below it, what a refusal offers; absent when no value fits (below is 0: an obstacle spans the state space)" },
              "why": { "type": "string", "description": "in plain words, naming the component or obstacle that sets it" },
              "see": { "type": "string", "description": "where the rule is explained" } } } }
        }
      },
      "FieldError": {
        "type": "object",
        "required": ["pointer", "message"],
        "properties": {
          "pointer": { "type": "string", "description": "RFC 6901 JSON pointer into the request body (\"\" for the whole body)" },
          "message": { "type": "string" },
          "fix": { "type": "number", "description": "a value of the field that clears this problem, when one is known (the message says it too)" }
        }
      },
      "Health": {
        "type": "object",
        "required": ["status", "service", "version", "formats", "threads", "renderer", "limits"],
        "properties": {
          "status": { "const": "ok" },
          "service": { "const": "funnelras" },
          "version": { "type": "string" },
          "formats": {
            "type": "object", "required": ["scenario", "result"],
            "properties": { "scenario": { "type": "string" }, "result": { "type": "string" } }
          },
          "threads": { "type": "integer", "minimum": 2 },
          "renderer": { "type": "boolean" },
          "limits": { "$ref": "#/components/schemas/Limits" },
          "load": {
            "type": "object", "required": ["connections", "cpu", "jobs", "sessions"],
            "description": "what the server carries now: its connections (I/O threads busy, queued, closed when idlest for a new one (evicted), past their deadline (timed_out)), its CPU slots for syntheses and renders (busy, waiting, refused with 503), its background jobs (running, queued, submitted, refused) and the synthesis requests that named a session (FunnelRAS-Session: sessions with one in hand now, requests entered and superseded since start)",
            "properties": { "connections": { "type": ["object", "null"] }, "cpu": { "type": "object" }, "jobs": { "type": "object" },
                            "sessions": { "type": "object", "additionalProperties": false, "required": ["open", "entered", "superseded"],
                                          "properties": { "open": { "type": "integer", "minimum": 0 }, "entered": { "type": "integer", "minimum": 0 },
                                                          "superseded": { "type": "integer", "minimum": 0 } } } }
          }
        }
      },
      "Limits": {
        "type": "object",
        "required": ["max_body_bytes", "max_obstacles", "max_starts", "max_horizon",
                     "max_iterations", "max_restarts", "budget_ms", "max_response_numbers"],
        "properties": {
          "max_body_bytes": { "type": "integer", "description": "--max-body" },
          "max_obstacles": { "type": "integer", "description": "--max-obstacles" },
          "max_starts": { "type": "integer", "description": "--max-starts" },
          "max_horizon": { "type": "number", "description": "s, --max-horizon" },
          "max_iterations": { "type": "integer", "description": "--max-iterations" },
          "max_restarts": { "type": "integer", "description": "--max-restarts" },
          "budget_ms": { "type": "integer", "description": "wall-clock budget of one request, encoding or drawing its answer included, --budget-ms" },
          "max_response_numbers": { "type": "integer", "description": "numbers in one answer's trajectories and funnels at most, --max-response-numbers" }
        }
      },
      "OpenApiDocument": {
        "type": "object",
        "required": ["openapi", "info", "paths", "components"],
        "properties": {
          "openapi": { "type": "string" },
          "info": { "type": "object" },
          "paths": { "type": "object" },
          "components": { "type": "object" }
        }
      },
      "Models": {
        "type": "object",
        "required": ["models"],
        "properties": {
          "models": { "type": "array", "items": { "$ref": "#/components/schemas/ModelInfo" } }
        }
      },
      "ModelInfo": {
        "type": "object",
        "required": ["kind", "description", "state_size", "constrained", "parameters",
                     "state_names", "input_names"],
        "properties": {
          "kind": { "type": "string" },
          "description": { "type": "string" },
          "state_size": { "type": ["integer", "null"], "description": "null when the scenario chooses it (dimension)" },
          "constrained": { "type": ["array", "null"], "items": { "type": "integer" } },
          "dimension": {
            "type": "object", "required": ["minimum", "maximum"],
            "properties": { "minimum": { "type": "integer" }, "maximum": { "type": "integer" },
                            "description": { "type": "string" } }
          },
          "parameters": { "type": "array", "items": {
            "type": "object", "required": ["name", "default", "description"],
            "properties": { "name": { "type": "string" }, "default": { "type": "number" },
                            "description": { "type": "string" } } } },
          "state_names": { "type": "array", "items": { "type": "string" } },
          "input_names": { "type": "array", "items": { "type": "string" } }
        }
      },
      "ParamTable": {
        "type": "object",
        "required": ["groups"],
        "properties": {
          "groups": { "type": "array", "items": {
            "type": "object", "required": ["name", "title", "fields"],
            "properties": {
              "name": { "type": "string" }, "title": { "type": "string" },
              "fields": { "type": "array", "items": {
                "type": "object",
                "required": ["name", "pointer", "label", "kind", "unit", "help", "rule", "schema", "default"],
                "properties": {
                  "name": { "type": "string" },
                  "pointer": { "type": "string", "description": "RFC 6901 pointer into the scenario, e.g. /params/funnel/rho0" },
                  "label": { "type": "string" },
                  "kind": { "enum": ["real", "integer", "choice"] },
                  "unit": { "type": "string" },
                  "help": { "type": "string" },
                  "rule": { "type": "string", "description": "the valid range in words, as range errors say it" },
                  "schema": { "type": "object", "description": "the field's JSON Schema, as in components/schemas/Params" },
                  "default": { "type": ["number", "string", "null"], "description": "null: computed from the arena (default_note)" },
                  "default_note": { "type": "string" },
                  "default_per_longest_side": { "type": "number" },
                  "slider": { "type": "object", "required": ["min", "max", "step", "log"],
                              "properties": { "min": { "type": "number" }, "max": { "type": "number" },
                                              "step": { "type": "number" }, "log": { "type": "boolean" } } } } } } } } }
        }
      },
      "ExampleList": {
        "type": "array",
        "items": {
          "type": "object",
          "required": ["name", "description", "file"],
          "properties": {
            "name": { "type": "string", "description": "for GET /api/v1/examples/{name}" },
            "description": { "type": "string" },
            "file": { "type": "string" }
          }
        }
      },
      "Numbers": { "type": "array", "items": { "type": "number" } },
      "Times": { "type": "array", "items": { "type": "number", "minimum": 0 }, "description": "seconds from the run's start, in order" },
      "Box": {
        "type": "object",
        "additionalProperties": false,
        "required": ["lower", "upper"],
        "properties": {
          "lower": { "$ref": "#/components/schemas/Numbers" },
          "upper": { "$ref": "#/components/schemas/Numbers" }
        }
      },
      "Target": {
        "type": "object",
        "additionalProperties": false,
        "required": ["lower", "upper"],
        "properties": {
          "lower": { "$ref": "#/components/schemas/Numbers" },
          "upper": { "$ref": "#/components/schemas/Numbers" },
          "eta": { "$ref": "#/components/schemas/Numbers", "description": "the point the reach funnel closes on; default: the centre of the target" }
        }
      },
      "Obstacle": {
        "oneOf": [
          { "type": "object", "additionalProperties": false, "required": ["shape", "lower", "upper"],
            "properties": { "id": { "type": "string", "minLength": 1 }, "shape": { "const": "box" },
                            "lower": { "$ref": "#/components/schemas/Numbers" },
                            "upper": { "$ref": "#/components/schemas/Numbers" } } },
          { "type": "object", "additionalProperties": false, "required": ["shape", "center", "radius"],
            "properties": { "id": { "type": "string", "minLength": 1 }, "shape": { "const": "ball" },
                            "center": { "$ref": "#/components/schemas/Numbers" },
                            "radius": { "type": "number", "exclusiveMinimum": 0 } } },
          { "type": "object", "additionalProperties": false, "required": ["shape", "vertices"],
            "properties": { "id": { "type": "string", "minLength": 1 }, "shape": { "const": "polygon" },
                            "vertices": { "type": "array", "minItems": 3,
                                          "items": { "type": "array", "minItems": 2, "maxItems": 2,
                                                     "items": { "type": "number" } } } } }
        ]
      },
      "Scenario": {
        "type": "object",
        "additionalProperties": false,
        "description": "Scenario format v1. Unknown fields are errors. state_space, target and obstacles live in the model's constrained components; a start is a full model state.",
        "required": ["model", "state_space", "target", "starts"],
        "properties": {
          "format": { "const": "funnel-ras/1" },
          "name": { "type": "string" },
          "description": { "type": "string" },
          "model": { "$ref": "#/components/schemas/Model" },
          "state_space": { "$ref": "#/components/schemas/Box" },
          "target": { "$ref": "#/components/schemas/Target" },
          "obstacles": { "type": "array", "items": { "$ref": "#/components/schemas/Obstacle" } },
          "starts": { "type": "array", "minItems": 1, "items": { "$ref": "#/components/schemas/Numbers" } },
          "params": { "$ref": "#/components/schemas/Params" }
        }
      },
      "ResultStreamLine": {
        "description": "One line of a streamed result (funnel-ras-result-stream/1): the first line, a run's, the last, or the problem that cut the stream short.",
        "oneOf": [
          { "type": "object", "title": "head", "additionalProperties": false,
            "required": ["format", "result", "runs"],
            "properties": {
              "format": { "const": "funnel-ras-result-stream/1" },
              "result": { "type": "object", "additionalProperties": false, "required": ["format"],
                          "description": "the result's members before its runs",
                          "properties": { "format": { "const": "funnel-ras-result/1" },
                                          "name": { "type": "string" } } },
              "runs": { "type": "integer", "minimum": 0, "description": "how many run lines follow" } } },
          { "type": "object", "title": "run", "additionalProperties": false, "required": ["index", "run"],
            "properties": { "index": { "type": "integer", "minimum": 0 },
                            "run": { "$ref": "#/components/schemas/Run" } } },
          { "type": "object", "title": "end", "additionalProperties": false, "required": ["end"],
            "properties": { "end": { "type": "object", "additionalProperties": false,
              "description": "the result's members after its runs",
              "required": ["stopped", "timing", "warnings"],
              "properties": { "stopped": { "$ref": "#/components/schemas/Result/properties/stopped" },
                              "thinned": { "$ref": "#/components/schemas/Result/properties/thinned" },
                              "timing": { "$ref": "#/components/schemas/Result/properties/timing" },
                              "warnings": { "$ref": "#/components/schemas/Result/properties/warnings" } } } } },
          { "type": "object", "title": "problem", "additionalProperties": false, "required": ["problem"],
            "properties": { "problem": { "$ref": "#/components/schemas/Problem" } } }
        ]
      },
      "Result": {
        "type": "object",
        "description": "Result format v1. The circumvents with the scenario are the whole controller and reproduce the trajectory.",
        "required": ["format", "runs", "warnings", "timing", "stopped"],
        "properties": {
          "format": { "const": "funnel-ras-result/1" },
          "name": { "type": "string" },
          "runs": { "type": "array", "items": { "$ref": "#/components/schemas/Run" } },
          "warnings": { "type": "array", "items": { "type": "string" } },
          "timing": { "type": "object", "required": ["total_ms"],
                      "properties": { "total_ms": { "type": "number" } } },
          "stopped": { "type": "boolean", "description": "cut short by the wall-clock budget (--budget-ms); runs marked stopped are partial" },
          "scenario": { "$ref": "#/components/schemas/Scenario", "description": "the scenario answered, embedded by the studio's result export; never written by the server" },
          "thinned": {
            "type": "object", "required": ["max_samples", "max_numbers", "reason"],
            "description": "present only when the response cap bound: the runs' trajectories and funnels would hold more numbers (a kept sample writes its state, its input and both funnel bounds) than the cap, so every run is thinned to at most max_samples samples (at least 3), shared by the input plots' buckets and the error-bounded thinning; each run's trajectory.tolerance states its larger deviation",
            "properties": { "max_samples": { "type": "integer", "minimum": 3 },
                            "max_numbers": { "type": "integer", "minimum": 1, "description": "the cap, --max-response-numbers" },
                            "reason": { "type": "string" } } }
        }
      },
      "Run": {
        "type": "object",
        "required": ["start", "status", "reason", "iterations", "attempts", "stopped",
                     "circumvents", "trajectory", "funnel", "metrics", "log"],
        "properties": {
          "start": { "$ref": "#/components/schemas/Numbers" },
          "status": { "enum": ["success", "failed", "rejected", "not_attempted", "no_path"], "description": "no_path: the guided strategy's guide found no path through the free space from the start to the target (the obstacles grown by the robot's radius and the clearance, on its finest grid); reason says at which cell size" },
          "reason": { "type": ["string", "null"] },
          "pointer": { "type": "string", "description": "the field a rejection concerns, e.g. /starts/1" },
          "iterations": { "type": "integer", "minimum": 0 },
          "attempts": { "type": "integer", "minimum": 0 },
          "end": { "enum": ["horizon", "certified", "failed", "stopped"] },
          "stopped": { "type": "boolean" },
          "circumvents": { "type": "array", "items": { "$ref": "#/components/schemas/Circumvent" } },
          "trajectory": {
            "type": "object", "required": ["t", "x", "u"],
            "properties": { "t": { "$ref": "#/components/schemas/Times" },
                            "x": { "type": "array", "items": { "$ref": "#/components/schemas/Numbers" } },
                            "u": { "type": "array", "items": { "$ref": "#/components/schemas/Numbers" } },
                            "tolerance": { "type": "number", "description": "the polyline through these samples lies within this distance of the continuous path, and the path within it of the polyline" } }
          },
          "funnel": {
            "type": "object", "required": ["t", "lower", "upper"],
            "properties": { "t": { "$ref": "#/components/schemas/Times" },
                            "lower": { "type": "array", "items": { "$ref": "#/components/schemas/Numbers" } },
                            "upper": { "type": "array", "items": { "$ref": "#/components/schemas/Numbers" } } }
          },
          "metrics": {
            "type": "object",
            "required": ["reach_time", "min_clearance", "clearance_tolerance", "max_abs_input",
                         "control_effort", "min_funnel_margin"],
            "properties": { "reach_time": { "type": ["number", "null"] },
                            "min_clearance": { "type": ["number", "null"], "description": "a lower bound on the smallest gap between the robot and any obstacle over the continuous trajectory; null without obstacles" },
                            "clearance_tolerance": { "type": ["number", "null"], "description": "min_clearance lies within this of the continuous trajectory's true minimum; null when the path cannot be bounded (its derivatives overflow) or, in a run stopped by the budget, when measuring was cut short before it was, min_clearance then being the smallest gap at the samples measured" },
                            "max_abs_input": { "type": "number" },
                            "control_effort": { "type": "number" },
                            "min_funnel_margin": { "type": "number" } }
          },
          "log": { "type": "array", "items": { "$ref": "#/components/schemas/IterationRecord" } },
          "legs": {
            "type": "array", "description": "present only for the guided strategy: the legs the run is made of, in order. The trajectory and funnel are the legs' back to back (the switching state appears twice, at the same time, once per leg), and circumvents is empty: each leg holds its own. A leg is the scenario's reach-and-stay problem with its own state space, its own target and the obstacles near it",
            "items": { "type": "object", "required": ["state_space", "target", "rho_inf", "start", "circumvents", "t_begin", "t_switch"],
                       "properties": { "state_space": { "$ref": "#/components/schemas/Box" },
                                       "target": { "$ref": "#/components/schemas/Box", "description": "a box around the waypoint; for the last leg the scenario's target or a part of it (to reach and stay in a part of T is to reach and stay in T)" },
                                       "rho_inf": { "type": "number", "description": "ρ∞ of the leg's funnel: the scenario's, or half of eqn:perform's bound when that is smaller" },
                                       "start": { "type": "array", "items": { "type": "number" }, "description": "the full model state at t_begin, every digit (the trajectory's samples are rounded and may be thinned): with the other fields it rebuilds the leg's problem exactly, as the exporter does" },
                                       "circumvents": { "type": "array", "items": { "$ref": "#/components/schemas/Circumvent" }, "description": "the leg's controller, times from the leg's start" },
                                       "t_begin": { "type": "number", "description": "run time at which the leg starts" },
                                       "t_switch": { "type": "number", "description": "run time at which the next leg takes over, inside this leg's target" } } }
          },
          "input_limit": {
            "type": "object", "description": "present when the scenario sets params.controller.input_limit",
            "required": ["limit", "met", "peak", "smoothness", "margin_time", "tried", "succeeded"],
            "properties": { "limit": { "type": "number" }, "met": { "type": "boolean" },
                            "peak": { "type": "number", "description": "the returned run's largest |u_k|" },
                            "smoothness": { "type": "number", "description": "k of the returned controller" },
                            "margin_time": { "type": "number", "description": "δt of the returned controller" },
                            "tried": { "type": "integer", "description": "settings synthesized" },
                            "succeeded": { "type": "integer", "description": "of those, the ones that reach, avoid and stay" } }
          }
        }
      },
      "Circumvent": {
        "type": "object",
        "required": ["obstacle", "dim", "side", "t_enter", "t_exit", "center", "radius", "height"],
        "properties": {
          "obstacle": { "type": "string" },
          "obstacle_index": { "type": "integer" },
          "dim": { "type": "integer", "minimum": 0 },
          "side": { "enum": ["lower", "upper"] },
          "t_enter": { "type": "number" }, "t_exit": { "type": "number" },
          "center": { "type": "number" }, "radius": { "type": "number" },
          "height": { "type": "number" }, "base": { "type": "number" },
          "smoothness": { "type": "number" }
        }
      },
      "Iterations": {
        "type": "object",
        "required": ["format", "run", "status", "reason", "pointer", "circumvents", "stopped", "iterations", "warnings"],
        "properties": {
          "format": { "const": "funnel-ras-iterations/1" },
          "run": { "type": "integer", "minimum": 0 },
          "status": { "$ref": "#/components/schemas/Run/properties/status" },
          "reason": { "type": ["string", "null"] },
          "pointer": { "type": ["string", "null"], "description": "for a rejected start, the field it concerns (e.g. /starts/1); its iterations are empty" },
          "circumvents": { "type": "array", "items": { "$ref": "#/components/schemas/Circumvent" }, "description": "the run's controller, as the result holds it" },
          "stopped": { "type": "boolean" },
          "iterations": { "type": "array", "items": { "allOf": [
            { "$ref": "#/components/schemas/IterationRecord" },
            { "type": "object", "required": ["trajectory", "funnel"],
              "properties": {
                "trajectory": { "anyOf": [ { "type": "null" }, { "$ref": "#/components/schemas/Run/properties/trajectory" } ] },
                "funnel": { "anyOf": [ { "type": "null" }, { "$ref": "#/components/schemas/Run/properties/funnel" } ] } } } ] } },
          "warnings": { "type": "array", "items": { "type": "string" } }
        }
      },
      "IterationRecord": {
        "type": "object",
        "required": ["attempt", "iteration", "hit", "choice", "outcome"],
        "properties": {
          "attempt": { "type": "integer" },
          "iteration": { "type": "integer" },
          "hit": { "anyOf": [ { "type": "null" }, {
            "type": "object", "required": ["obstacle", "t_enter", "t_exit"],
            "properties": { "obstacle": { "type": "string" }, "t_enter": { "type": "number" },
                            "t_exit": { "type": "number" } } } ] },
          "choice": { "anyOf": [ { "type": "null" }, {
            "type": "object", "required": ["dim", "side", "why"],
            "properties": { "dim": { "type": "integer" }, "side": { "enum": ["lower", "upper"] },
                            "why": { "type": "string" } } } ] },
          "outcome": { "type": "string" }
        }
      }
    }
})json";

// One schema per model kind, from the engine's catalogue: kind, its dimension when it takes
// one, and its parameters; nothing else (the codec rejects unknown fields).
Json ModelSchema() {
  Json kinds = Json::array();
  for (const auto& info : ModelCatalog()) {
    Json properties = {{"kind", {{"const", info.kind}}}};
    Json required = {"kind"};
    if (info.has_dimension) {
      properties["dimension"] = {{"type", "integer"}, {"minimum", 1}, {"maximum", 64}};
      required.push_back("dimension");
    }
    for (const auto& parameter : info.parameters) {
      properties[parameter.name] = {{"type", "number"},
                                    {"default", parameter.default_value},
                                    {"description", parameter.description}};
    }
    kinds.push_back({{"type", "object"},
                     {"title", info.kind},
                     {"description", info.description},
                     {"additionalProperties", false},
                     {"required", std::move(required)},
                     {"properties", std::move(properties)}});
  }
  return {{"oneOf", std::move(kinds)}};
}

}  // namespace

nlohmann::json BuildOpenApi(const ServerLimits& limits) {
  Json doc = Json::parse(kDocument);
  doc["components"] = Json::parse(kComponents);
  doc["info"]["version"] = kVersion;
  Json& schemas = doc["components"]["schemas"];
  schemas["Model"] = ModelSchema();
  schemas["Params"] = codec::ParamsSchema();
  schemas["Scenario"]["properties"]["format"]["const"] = codec::kScenarioFormat;
  schemas["Result"]["properties"]["format"]["const"] = codec::kResultFormat;
  schemas["Map"]["properties"]["format"]["const"] = codec::kMapFormat;
  schemas["ResultStreamLine"]["oneOf"][0]["properties"]["format"]["const"] =
      codec::kResultStreamFormat;
  schemas["ResultStreamLine"]["oneOf"][0]["properties"]["result"]["properties"]["format"]
         ["const"] = codec::kResultFormat;

  // The bounds this server enforces, as the schema's own limits.
  Json& scenario = schemas["Scenario"]["properties"];
  scenario["obstacles"]["maxItems"] = limits.max_obstacles;
  scenario["starts"]["maxItems"] = limits.max_starts;
  Json& algorithm = schemas["Params"]["properties"]["algorithm"]["properties"];
  algorithm["horizon"]["maximum"] = limits.max_horizon;
  algorithm["max_iterations"]["maximum"] = limits.max_iterations;
  algorithm["restarts"]["maximum"] = limits.max_restarts;
  doc["paths"]["/api/v1/synthesize"]["post"]["requestBody"]["description"] =
      "At most " + std::to_string(limits.max_body_bytes) + " bytes (--max-body); the answer " +
      "is due within " + std::to_string(limits.budget.count()) + " ms (--budget-ms) and " +
      "holds at most " + std::to_string(limits.max_response_numbers) +
      " numbers in its trajectories and funnels (--max-response-numbers).";
  return doc;
}

}  // namespace funnelras
