#pragma once
// cpp-httplib's types as the private headers name them, without httplib.h: that header must
// come after the engine's (its <resolv.h> defines a `_res` macro that would rewrite a
// parameter name inside Eigen's headers), so only .cpp files include it, last.

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib
