#pragma once
// Where Debian's cpp-httplib (0.11.4) does not do what the server needs, and what it does
// instead.

#include <string>

#include "httplib_fwd.h"

namespace funnelras::http {

/// Sends what `res` holds, then ends the connection. cpp-httplib decides before routing
/// whether a connection carries another request, and a "Connection: close" header does not
/// change its mind: the bytes after a refused head (an unread body) would be read as the next
/// request. A content provider that reports failure once it has written the whole body does;
/// it closes lingering (ConnectionPool::LingeringClose), so a client still sending the unread
/// body reads the answer instead of a reset.
void EndConnectionAfter(httplib::Response& res);

/// Hides `coding` ("br", "gzip") in every Accept-Encoding of `req`, so the server answers as
/// if the client had not offered it (cpp-httplib's own compression and the stream's alike).
/// Brotli always: Debian's libcpp-httplib compresses with Brotli at quality 11 whenever a
/// client accepts "br", ~0.75 s for one paper-fig result (510 kB) and ~2.8 s for three.js, on
/// every request a browser makes; gzip takes ~30 ms for the same result. Gzip for a client on
/// this machine (ServerOptions::gzip_loopback).
void RefuseEncoding(httplib::Request& req, const std::string& coding);
/// Whether `address` (a Request's remote_addr: "127.0.0.1", "::1", "::ffff:127.0.0.1") is a
/// loopback address, so the peer is on this machine.
bool IsLoopback(const std::string& address);
/// Drops the ranges of `req` where the server answers whole: on the API (a range of a
/// computed answer means nothing, and cpp-httplib wrote 400 ranges of a 286 kB result as a
/// 114 MB multipart answer) and on files asked for more than one range (1500 ranges of
/// index.html came back as 9.4 MB). One range of a file is served as asked.
void LimitRanges(httplib::Request& req);

}  // namespace funnelras::http
