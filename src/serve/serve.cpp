// texbake serve: a local HTTP server with a live preview of a graph's
// outputs, its parameters as controls built from the registry, and an HTTP
// API (docs/serve.md), in front of a Session (session.h: the bake and watch
// threads). Nothing a request names reaches the file system: outputs are
// looked up among the graph's own, assets among the embedded ones.

#include <httplib.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <set>
#include <thread>

#include "serve/assets.h"
#include "serve/serve.h"
#include "serve/session.h"
#include "texbake/error.h"

namespace texbake::serve {

namespace {

constexpr int kThreads = 16;      ///< requests served at once
constexpr int kEventClients = 6;  ///< /api/events streams open at once (each holds a thread)

bool isLoopback(const std::string& host) { return host == "127.0.0.1" || host == "localhost" || host == "::1"; }

void reply(httplib::Response& res, int status, const json& j) {
    res.status = status;
    res.set_content(j.dump(), "application/json");
}

/// The server's options, bound to the host and port asked for; the port bound.
int bindServer(httplib::Server& svr, const Options& o) {
    svr.new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
    svr.set_payload_max_length(1 << 20);  // 413 beyond
    // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a
    // second server would share a port in use instead of failing to bind.
    // TCP_NODELAY (inherited by every accepted socket): httplib writes a
    // response's headers and body apart, which Nagle's algorithm and the
    // client's delayed ACK held back 40 ms per response (bench/serve_latency.py).
    svr.set_socket_options([](socket_t sock) {
        int yes = 1;
        setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
        setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
    });
    svr.set_keep_alive_max_count(100);
    svr.set_read_timeout(5);
    svr.set_write_timeout(5);

    const std::string& bindHost = o.host;
    int port = o.port;
    if (port == 0) {
        port = svr.bind_to_any_port(bindHost);
        if (port < 0) throw Error("--host " + bindHost, "cannot listen there");
    } else if (!svr.bind_to_port(bindHost, port)) {
        throw Error("--port " + std::to_string(port), "cannot listen on " + bindHost + ":" + std::to_string(port) +
                                                         " (in use? --port 0 picks a free port)");
    }
    return port;
}

/// DNS rebinding: a page from elsewhere that resolves its name to this
/// address must not reach the API, so only our own names are served.
void acceptOwnNamesOnly(httplib::Server& svr, const std::string& bindHost, int port) {
    std::set<std::string> hosts = {"127.0.0.1:" + std::to_string(port), "localhost:" + std::to_string(port),
                                   "[::1]:" + std::to_string(port)};
    if (!isLoopback(bindHost)) hosts.insert((bindHost.find(':') != std::string::npos ? "[" + bindHost + "]" : bindHost) +
                                            ":" + std::to_string(port));
    svr.set_pre_routing_handler([hosts](const httplib::Request& req, httplib::Response& res) {
        if (!hosts.count(req.get_header_value("Host"))) {
            reply(res, 403, {{"error", "the Host header is not this server's own name"}, {"where", ""}});
            return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });

}

/// The page's assets and the API, each route a call on the session.
void addRoutes(httplib::Server& svr, Session& session) {
    for (const Asset& a : assets())
        svr.Get(a.path == std::string("index.html") ? "/" : "/" + std::string(a.path), [a](const httplib::Request&, httplib::Response& res) {
            res.set_content(std::string(reinterpret_cast<const char*>(a.data), a.size), a.type);
            res.set_header("Cache-Control", "no-store");
        });
    svr.Get("/api/graph", [&](const httplib::Request&, httplib::Response& res) { reply(res, 200, session.graphJson()); });
    svr.Post("/api/set", [&](const httplib::Request& req, httplib::Response& res) {
        int status = 200;
        json j = session.set(req.body, status);
        reply(res, status, j);
    });
    svr.Post("/api/save", [&](const httplib::Request&, httplib::Response& res) {
        int status = 200;
        json j = session.save(status);
        reply(res, status, j);
    });
    svr.Get("/api/probe", [&](const httplib::Request& req, httplib::Response& res) {
        if (!req.has_param("x") || !req.has_param("y")) {
            reply(res, 400, {{"error", "probe needs x and y (and node)"}, {"where", ""}});
            return;
        }
        int status = 200;
        json j = session.probe(req.get_param_value("node"), req.get_param_value("x"), req.get_param_value("y"), status);
        reply(res, status, j);
    });
    svr.Get(R"(/api/outputs/(.+))", [&](const httplib::Request& req, httplib::Response& res) {
        std::string png;
        if (!session.preview(req.matches[1], png)) {
            reply(res, 404, {{"error", "no output " + std::string(req.matches[1]) + " (or not baked yet)"}, {"where", ""}});
            return;
        }
        res.set_content(png, "image/png");
        res.set_header("Cache-Control", "no-store");
    });
    svr.Get(R"(/api/golden/(.+))", [&](const httplib::Request& req, httplib::Response& res) {
        std::string png;
        if (!session.golden(req.matches[1], png)) {
            reply(res, 404, {{"error", "no golden image for " + std::string(req.matches[1])}, {"where", ""}});
            return;
        }
        res.set_content(png, "image/png");
    });
    svr.Get(R"(/api/diff/(.+))", [&](const httplib::Request& req, httplib::Response& res) {
        int status = 200;
        json j = session.diff(req.matches[1], status);
        reply(res, status, j);
    });
    auto eventClients = std::make_shared<std::atomic<int>>(0);
    svr.Get("/api/events", [&, eventClients](const httplib::Request&, httplib::Response& res) {
        if (eventClients->fetch_add(1) >= kEventClients) {
            eventClients->fetch_sub(1);
            reply(res, 503, {{"error", "too many event streams open"}, {"where", ""}});
            return;
        }
        // The latest bake first (a page that opens the stream shows the current state), then each new one.
        auto seen = std::make_shared<uint64_t>(session.eventSeq() ? session.eventSeq() - 1 : 0);
        res.set_header("Cache-Control", "no-store");
        res.set_chunked_content_provider(
            "text/event-stream",
            [&session, seen](size_t, httplib::DataSink& sink) {
                std::string data;
                if (!session.nextEvent(*seen, data, std::chrono::milliseconds(2000))) {
                    sink.done();
                    return false;
                }
                const std::string msg = data.empty() ? std::string(": keep-alive\n\n") : "data: " + data + "\n\n";
                return sink.write(msg.data(), msg.size());
            },
            [eventClients](bool) { eventClients->fetch_sub(1); });
    });

}

}  // namespace

int run(const Options& o, const std::function<void(const std::string&)>& listening) {
    // SIGINT and SIGTERM end the server from a thread of their own (every
    // thread started below inherits the mask).
    sigset_t stopSignals;
    sigemptyset(&stopSignals);
    sigaddset(&stopSignals, SIGINT);
    sigaddset(&stopSignals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);

    Session session(o);
    httplib::Server svr;
    const int port = bindServer(svr, o);
    const std::string& bindHost = o.host;
    acceptOwnNamesOnly(svr, bindHost, port);
    addRoutes(svr, session);

    std::thread signals([&] {
        int sig = 0;
        sigwait(&stopSignals, &sig);
        session.stop();
        svr.stop();
    });
    session.start();
    const std::string shownHost = bindHost.find(':') != std::string::npos ? "[" + bindHost + "]" : bindHost;
    listening("http://" + shownHost + ":" + std::to_string(port) + "/");
    if (!isLoopback(bindHost))
        std::fprintf(stderr, "texbake: warning: --host %s: the server is reachable from other machines; it has no "
                             "authentication\n", bindHost.c_str());
    svr.listen_after_bind();
    session.stop();
    pthread_kill(signals.native_handle(), SIGTERM);  // ends the signal thread if it still waits
    signals.join();
    return 0;
}

}  // namespace texbake::serve
