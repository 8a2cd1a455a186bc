#pragma once
// What texbake needs from the operating system beyond POSIX and C++: where
// the running program is and how a module is opened. Linux here
// (/proc/self/exe, dlopen); a macOS or Windows port changes this file
// (_NSGetExecutablePath and dlopen; GetModuleFileName and LoadLibrary).

#include <filesystem>
#include <string>

namespace texbake::platform {

/// The folder of the running program's file; empty if unknown.
std::filesystem::path programFolder();

/// The function `entry` of the shared library `file`, loaded once; null with
/// `error` set when it cannot be loaded or lacks the function.
void* moduleFunction(const std::filesystem::path& file, const char* entry, std::string& error);

}  // namespace texbake::platform
