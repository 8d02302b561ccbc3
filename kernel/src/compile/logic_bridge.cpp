// The compiler's one door into the logic engine.
#include <sstream>

#include "compile_internal.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/engine.hpp"

namespace semap::compile {

logic::GroundProgram groundProgramText(const std::string& text, const std::string& name, const world::WorldModel& w) {
  logic::Program program;
  DiagnosticSink sink;
  sink.addSource(std::make_shared<SourceBuffer>(name, text));
  if (!program.loadString(text, sink, name))
    throw InputError("internal: the generated knowledge base was refused by the logic engine:\n" +
                     sink.renderToString());
  // Inline knowledge is read where it was written: padding with the lines
  // and columns before it makes the engine's diagnostics point into the
  // world file.
  for (const auto& k : w.knowledge) {
    std::string padded(static_cast<size_t>(std::max(0, k.location.line - 1)), '\n');
    padded.append(static_cast<size_t>(std::max(0, k.location.column - 1)), ' ');
    padded += k.text;
    for (const auto& file : w.files)
      if (file == k.location.file) sink.addSource(SourceBuffer::fromFile(file));
    if (!program.loadString(padded, sink, k.location.file)) throw InputError(sink.renderToString());
  }
  return program.ground();
}

}  // namespace semap::compile
