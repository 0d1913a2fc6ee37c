#include "synthesis_stream.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "funnelras/synthesize.h"
#include "problem_details.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

#include "connection_pool.h"

namespace funnelras::http {
namespace {

// Whether a header's comma-separated list names `token` (before any parameters) with a
// quality other than 0.
bool ListsToken(const std::string& header, const std::string& token) {
  std::size_t begin = 0;
  while (begin <= header.size()) {
    std::size_t end = header.find(',', begin);
    if (end == std::string::npos) end = header.size();
    std::string item = header.substr(begin, end - begin);
    const std::size_t semicolon = item.find(';');
    std::string name = item.substr(0, semicolon);
    const auto trim = [](std::string& s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
    };
    trim(name);
    if (name.size() == token.size() &&
        std::equal(name.begin(), name.end(), token.begin(), [](char a, char b) {
          return std::tolower(static_cast<unsigned char>(a)) == b;
        })) {
      std::string rest = semicolon == std::string::npos ? "" : item.substr(semicolon + 1);
      trim(rest);
      const bool refused = rest.rfind("q=0", 0) == 0 &&
                           rest.find_first_not_of("0.", 2) == std::string::npos;
      if (!refused) return true;
    }
    begin = end + 1;
  }
  return false;
}

// gzip, each line compressed and flushed (Z_SYNC_FLUSH) so the client can decode it at once.
class LineGzip {
 public:
  LineGzip() {
    // 15 + 16: a gzip wrapper around a 32 KiB window. Level 1: on a paper-fig answer (162 kB
    // of numbers) it writes 61 kB in 1.7 ms where zlib's default, 6, writes 55 kB in 7.8 ms,
    // and the last run's line is compressed while the studio waits for it.
    if (deflateInit2(&stream_, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
      throw std::runtime_error("zlib: deflateInit2 failed");
    }
  }
  ~LineGzip() { deflateEnd(&stream_); }
  LineGzip(const LineGzip&) = delete;
  LineGzip& operator=(const LineGzip&) = delete;

  std::string Line(const std::string& text) { return Deflate(text, Z_SYNC_FLUSH); }
  std::string Finish() { return Deflate("", Z_FINISH); }

 private:
  std::string Deflate(const std::string& text, int flush) {
    std::string out;
    stream_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
    stream_.avail_in = static_cast<uInt>(text.size());
    char buffer[16384];
    int status = Z_OK;
    do {
      stream_.next_out = reinterpret_cast<Bytef*>(buffer);
      stream_.avail_out = sizeof buffer;
      status = deflate(&stream_, flush);
      if (status == Z_STREAM_ERROR) throw std::runtime_error("zlib: deflate failed");
      out.append(buffer, sizeof buffer - stream_.avail_out);
    } while (stream_.avail_out == 0 || (flush == Z_FINISH && status != Z_STREAM_END));
    return out;
  }

  z_stream stream_{};
};

// The lines of one answer, written to cpp-httplib's sink; once a write fails (the client has
// gone) the rest are dropped and the connection is marked abandoned, which stops the synthesis.
class LineWriter {
 public:
  LineWriter(httplib::DataSink& sink, bool gzip) : sink_(sink) {
    if (gzip) gzip_ = std::make_unique<LineGzip>();
  }
  void Write(const std::string& line) { Send(gzip_ ? gzip_->Line(line) : line); }
  /// Whether every line so far was written (the client is still there).
  bool ok() const { return ok_; }
  /// The end of the answer; false when it could not all be written.
  bool Finish() {
    if (gzip_) Send(gzip_->Finish());
    return ok_;
  }

 private:
  void Send(const std::string& bytes) {
    if (!ok_ || bytes.empty()) return;  // an empty write would tell cpp-httplib "no more"
    if (!sink_.write(bytes.data(), bytes.size())) {
      ok_ = false;
      ConnectionPool::Abandon();
    }
  }
  httplib::DataSink& sink_;
  std::unique_ptr<LineGzip> gzip_;
  bool ok_ = true;
};

void Stream(StreamedSynthesis& job, LineWriter& out) {
  const Scenario& scenario = job.problem.scenario();
  codec::ResultStream lines(scenario, scenario.starts.size(), job.options);
  out.Write(lines.Head());
  try {
    SynthesisOptions options;
    options.share_time = true;  // as the plain answer's (SynthesizeWithinLimits)
    options.threads = 1 + job.spare.size();
    options.on_run = [&](std::size_t index, const RunResult& run) {
      if (out.ok()) out.Write(lines.Run(index, run));  // else nobody reads it: the work stops
    };
    SynthesisResult result = funnelras::Synthesize(
        job.problem, options, job.budget.Leaving(EncodingReserve(job.budget)));
    job.ReleaseSlots();
    WarnIfStopped(result, job.budget, job.stopping.load());
    out.Write(lines.End(result));
  } catch (...) {
    job.ReleaseSlots();
    out.Write(codec::ResultStream::Problem(ProblemBody(InternalError(std::current_exception()))));
  }
}

}  // namespace

bool WantsStream(const httplib::Request& req) {
  return ListsToken(req.get_header_value("Accept"), kNdjson);
}

void AnswerAsStream(const httplib::Request& req, httplib::Response& res,
                    std::shared_ptr<StreamedSynthesis> job) {
  const bool gzip = ListsToken(req.get_header_value("Accept-Encoding"), "gzip");
  res.status = 200;
  // cpp-httplib does not compress this media type itself, so the lines are gzipped here.
  if (gzip) res.set_header("Content-Encoding", "gzip");
  res.set_header("Vary", "Accept, Accept-Encoding");
  res.set_chunked_content_provider(
      kNdjson, [job = std::move(job), gzip](std::size_t, httplib::DataSink& sink) {
        // The answer is being written, and the synthesis runs: no deadline but the budget's,
        // and the watchdog looks out for a client that goes.
        ConnectionPool::RequestInHand();
        bool written = false;
        try {
          LineWriter out(sink, gzip);
          Stream(*job, out);
          written = out.Finish();
        } catch (...) {
          // Only zlib's own failure gets here; the answer cannot be ended well: cut it short.
          job->ReleaseSlots();
        }
        ConnectionPool::Answering();
        if (written) sink.done();
        return written;
      });
}

}  // namespace funnelras::http
