#!/usr/bin/env python3
"""Turns the docstrings of the stub (uwbkit/_uwbkit.pyi) into a C++ header for the extension,
so the stub is the one source of the module's documentation: help(uwbkit.x) shows the same
text as the stub. Keys: "name" for module-level names, "Class.method" for members,
"__module__" for the module docstring. Usage: stub_docs.py STUB OUT_HEADER
"""
import ast
import sys


def entries(tree):
    yield "__module__", ast.get_docstring(tree) or ""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            yield node.name, ast.get_docstring(node) or ""
        if isinstance(node, ast.ClassDef):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef):
                    yield f"{node.name}.{sub.name}", ast.get_docstring(sub) or ""


def main():
    stub, out = sys.argv[1], sys.argv[2]
    tree = ast.parse(open(stub).read(), stub)
    lines = ["// Generated from uwbkit/_uwbkit.pyi by python/stub_docs.py: do not edit.",
             "#pragma once", "#include <cstring>", "#include <stdexcept>", "#include <string>",
             "namespace uwbpy {", "struct DocEntry { const char* key; const char* text; };",
             "inline constexpr DocEntry kDocs[] = {"]
    for key, text in entries(tree):
        if not text:
            sys.exit(f"{stub}: {key} has no docstring")
        if ")uwbdoc\"" in text:
            sys.exit(f"{stub}: {key}: docstring holds the raw-string delimiter")
        lines.append(f'  {{"{key}", R"uwbdoc({text})uwbdoc"}},')
    lines += ["};",
              "/// The stub's docstring of `key`; a binding without one fails at import.",
              "inline const char* doc(const char* key) {",
              "  for (const DocEntry& e : kDocs)",
              "    if (std::strcmp(e.key, key) == 0) return e.text;",
              '  throw std::logic_error(std::string("uwbkit: no docstring for ") + key + " in _uwbkit.pyi");',
              "}", "}  // namespace uwbpy", ""]
    text = "\n".join(lines)
    try:
        if open(out).read() == text:
            return
    except OSError:
        pass
    open(out, "w").write(text)


if __name__ == "__main__":
    main()
