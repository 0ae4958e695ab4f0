// CSV as RFC 4180 writes it: fields separated by commas, records ended by CRLF, a field holding a
// comma, a double quote, CR or LF enclosed in double quotes with its double quotes doubled. For
// `chainlab export` (pandas' and R's readers take it as it is).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace chainlab {

// One field, quoted only where RFC 4180 requires it.
std::string CsvField(std::string_view text);
// One record: the fields, quoted where needed, joined by commas, ended by "\r\n".
std::string CsvRecord(const std::vector<std::string>& fields);

}  // namespace chainlab
