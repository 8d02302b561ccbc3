// The ProbLog operator table: Prolog's standard operators plus the
// probabilistic annotation `::`, the reverse implication `<-` and `=>` of
// library(collect).

#include "semap/logic/operators.hpp"

#include <unordered_map>

namespace semap::logic {

namespace {

const std::unordered_map<std::string, OpDef>& infixTable() {
  static const std::unordered_map<std::string, OpDef> table = {
      {":-", {1200, OpType::XFX}}, {"-->", {1200, OpType::XFX}}, {"<-", {1200, OpType::XFX}},
      {";", {1100, OpType::XFY}},  {"|", {1100, OpType::XFY}},   {"=>", {1100, OpType::XFX}},
      {"->", {1050, OpType::XFY}}, {"*->", {1050, OpType::XFY}}, {",", {1000, OpType::XFY}},
      {"&", {1000, OpType::XFY}},  {"::", {975, OpType::XFX}},   {"=", {700, OpType::XFX}},
      {"\\=", {700, OpType::XFX}}, {"==", {700, OpType::XFX}},   {"\\==", {700, OpType::XFX}},
      {"@<", {700, OpType::XFX}},  {"@>", {700, OpType::XFX}},   {"@=<", {700, OpType::XFX}},
      {"@>=", {700, OpType::XFX}}, {"=..", {700, OpType::XFX}},  {"is", {700, OpType::XFX}},
      {"=:=", {700, OpType::XFX}}, {"=\\=", {700, OpType::XFX}}, {"<", {700, OpType::XFX}},
      {">", {700, OpType::XFX}},   {"=<", {700, OpType::XFX}},   {">=", {700, OpType::XFX}},
      {":", {200, OpType::XFY}},   {"+", {500, OpType::YFX}},    {"-", {500, OpType::YFX}},
      {"/\\", {500, OpType::YFX}}, {"\\/", {500, OpType::YFX}},  {"xor", {500, OpType::YFX}},
      {"#", {500, OpType::YFX}},   {"*", {400, OpType::YFX}},    {"/", {400, OpType::YFX}},
      {"//", {400, OpType::YFX}},  {"rem", {400, OpType::YFX}},  {"mod", {400, OpType::YFX}},
      {"div", {400, OpType::YFX}}, {"<<", {400, OpType::YFX}},   {">>", {400, OpType::YFX}},
      {"**", {200, OpType::XFX}},  {"^", {200, OpType::XFY}},
  };
  return table;
}

const std::unordered_map<std::string, OpDef>& prefixTable() {
  static const std::unordered_map<std::string, OpDef> table = {
      {":-", {1200, OpType::FX}}, {"?-", {1200, OpType::FX}}, {"\\+", {900, OpType::FY}},
      {"not", {900, OpType::FY}}, {"-", {200, OpType::FY}},   {"+", {200, OpType::FY}},
      {"\\", {200, OpType::FY}},
  };
  return table;
}

}  // namespace

const OpDef* infixOp(const std::string& name) {
  auto& t = infixTable();
  auto it = t.find(name);
  return it == t.end() ? nullptr : &it->second;
}

const OpDef* prefixOp(const std::string& name) {
  auto& t = prefixTable();
  auto it = t.find(name);
  return it == t.end() ? nullptr : &it->second;
}

}  // namespace semap::logic
