// The module texbake-serve.so: texbake serve with cpp-httplib (and the
// OpenSSL it is built with), loaded by the program only for that command
// (core/module_loader.h), so that no other command pays their load time.
// texbake's own functions are the program's.

#include "serve/serve.h"

extern "C" __attribute__((visibility("default"))) int texbake_serve(const texbake::serve::Options* options,
                                                                     void (*listening)(const char* url)) {
    return texbake::serve::run(*options, [listening](const std::string& url) { listening(url.c_str()); });
}
