#include "commands.h"
#include "terminal_progress.h"

#include "accrete/core/errors.h"
#include "accrete/core/report.h"
#include "accrete/core/verify.h"

#include <cstdio>
#include <fstream>
#include <system_error>

namespace accrete::app {

namespace {

// Writes `text` beside `path` and moves it into place, so that a failed write leaves what was
// there.
void writeReplacing(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::path staged = path;
  staged += ".partial";
  {
    std::ofstream out(staged, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(staged, ec);
      throw core::Error("cannot write", path.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(staged, path, ec);
  if (ec) {
    std::filesystem::remove(staged, ec);
    throw core::Error("cannot write: " + ec.message(), path.string());
  }
}

} // namespace

int runVerify(const CommandLine& cl) {
  const std::filesystem::path folder = *cl.input;
  if (cl.json && std::filesystem::is_directory(*cl.json))
    throw core::Error("is a folder; --json takes a file", cl.json->string());
  TerminalProgress progress(!cl.quiet);
  CancelOnSignal cancelOnSignal(progress);
  try {
    const core::VerifyInput input = core::readVerifyInput(folder);
    const core::Verification v = core::computeVerification(input, {}, &progress);
    progress.clear();
    if (cl.json)
      writeReplacing(*cl.json, core::formatJson(core::verificationToJson(v)));
    std::fputs(core::verificationTable(v).c_str(), stdout);
    std::printf("accrete: verify: %s: %s (%.2f s)\n", folder.string().c_str(),
                core::verificationSummary(v).c_str(), v.seconds);
    return v.passed() ? kExitOk : kExitVerifyFailed;
  } catch (...) {
    progress.clear();
    throw;
  }
}

} // namespace accrete::app
