// The style sheet and script every report page links (assets/report.css, report.js).
#pragma once

namespace chute::cli::report {

extern const char* const kStyleSheet;
extern const char* const kScript;

}  // namespace chute::cli::report
