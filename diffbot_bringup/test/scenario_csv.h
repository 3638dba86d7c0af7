#pragma once

// Reading the scenario runner's CSV files in the rostests (independent of the runner's writer).

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_testing
{

/// \brief A CSV file: its header fields and its rows of fields, as text.
struct CsvTable
{
  bool ok = false;                              ///< the file could be read
  std::string header_line;                      ///< the first line, as written
  std::vector<std::string> header;              ///< its fields
  std::vector<std::vector<std::string>> rows;   ///< every other line, split at ','
};

/// \brief Splits a line at ','.
inline std::vector<std::string> splitCsvLine(const std::string& line)
{
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ','))
  {
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == ',')
  {
    fields.emplace_back();
  }
  return fields;
}

/// \brief Reads a CSV file with a header line.
inline CsvTable readCsv(const std::string& path)
{
  CsvTable table;
  std::ifstream file(path);
  if (!file)
  {
    return table;
  }
  std::string line;
  if (!std::getline(file, line))
  {
    return table;
  }
  table.header_line = line;
  table.header = splitCsvLine(line);
  while (std::getline(file, line))
  {
    table.rows.push_back(splitCsvLine(line));
  }
  table.ok = true;
  return table;
}

/// \brief Parses a whole field as a double ("nan" included); false when it is not a number.
inline bool parseNumber(const std::string& text, double& value)
{
  if (text.empty())
  {
    return false;
  }
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

/// \brief Index of a column in the header, or -1.
inline int columnIndex(const CsvTable& table, const std::string& name)
{
  for (size_t i = 0; i < table.header.size(); ++i)
  {
    if (table.header[i] == name)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace diffbot_testing
