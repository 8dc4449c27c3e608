#include "server/runtime/app_impl.hpp"

namespace bisnav::detail {

AppImpl::AppImpl(ServerConfig cfg, ScenarioConfig sc, std::shared_ptr<const VehicleModel> model,
                 std::unique_ptr<ManualClock> clock, std::unique_ptr<ControlBackend> backend, http::AuthStore auth)
    : cfg_(std::move(cfg)),
      scenario_(std::move(sc)),
      model_(std::move(model)),
      clock_(std::move(clock)),
      sim_clock_(*clock_),
      backend_(std::move(backend)),
      maps_(cfg_.maps_dir),
      auth_(std::move(auth)),
      sessions_(std::chrono::seconds(static_cast<long>(cfg_.session_ttl_h * 3600))),
      limiter_(cfg_.login_max_failures, std::chrono::seconds(cfg_.login_window_s)),
      statics_(http::StaticFiles::load(cfg_.web_root)),
      server_(std::make_shared<http::ServerContext>()),
      t0_(std::chrono::steady_clock::now()) {
  slam_ = std::make_unique<SlamWorker>(model_, SlamWorkerOptions{}, scenario_.sim.initial.pose());
  auto& L = server_->limits;
  L.max_connections = cfg_.max_connections;
  L.read_timeout = std::chrono::seconds(cfg_.read_timeout_s);
  L.idle_timeout = std::chrono::seconds(cfg_.idle_timeout_s);
  L.upload_bytes = static_cast<std::size_t>(cfg_.upload_limit_mb) << 20;
  L.ws_queue = static_cast<std::size_t>(cfg_.ws_queue);
  server_->allowed_origins = cfg_.allowed_origins;
  server_->now = [this] { return uptime(); };
  services_.server = server_;
  services_.auth = &auth_;
  services_.sessions = &sessions_;
  services_.limiter = &limiter_;
  services_.lease = &lease_;
  services_.backend = this;
  services_.statics = &statics_;
  services_.setup = &setup_;
  services_.serial = scenario_.vehicle.name + "-" + backend_->name();
  services_.run_blocking = [this](std::function<void()> job) { net::post(auth_pool_, std::move(job)); };
  services_.audit = spdlog::get("audit");
  http::addApiRoutes(services_);
  hub_ = std::make_shared<ws::TelemetryHub>(ioc_, services_);
  hub_->start();
  server_->on_upgrade = ws::makeUpgradeHandler(services_, hub_);
  refreshActiveMap();
  if (auto active = maps_.active()) {
    (void)wf_.apply(ev::ActivateMap{*active}, 0.0);
    mission_state_.store(wf_.state());
    if (auto m = maps_.get(*active)) slam_->localise(m->landmarks, std::nullopt);
  }
}

AppImpl::~AppImpl() {
  shutdownWorkers();
  auth_pool_.join();
}

int AppImpl::run() {
  auto l = http::Listener::create(ioc_, cfg_.address, static_cast<unsigned short>(cfg_.port), server_);
  if (!l) {
    spdlog::error("{}", l.error().toString());
    return 1;
  }
  listener_ = *l;
  listener_->run();
  if (auth_.empty()) {
    const std::string token = http::randomHex(16);
    setup_.set(token);
    spdlog::warn("no users yet: POST /api/v1/auth/setup with this one-time setup token, or run bisnavd --set-password");
    std::fprintf(stderr, "setup token: %s\n", token.c_str());
  }
  std::printf("bisnavd listening on http://%s:%u\n", cfg_.address.c_str(), listener_->port());
  std::fflush(stdout);
  spdlog::info("bisnavd {} listening on http://{}:{} (backend {}, scenario {}, UI: {})", BISNAV_VERSION, cfg_.address,
               listener_->port(), cfg_.backend, scenario_.name, statics_.hasUi() ? "built" : "placeholder");
  net::signal_set signals(ioc_, SIGINT, SIGTERM);
  signals.async_wait([this](const boost::system::error_code& ec, int sig) {
    if (!ec) {
      spdlog::info("signal {}: stopping the car, then shutting down", sig);
      requestStop();
    }
  });
  control_thread_ = std::thread([this] { controlLoop(); });
  planner_thread_ = std::thread([this] { plannerLoop(); });
  // The control thread above everything else: SCHED_FIFO when permitted. Else it stays SCHED_OTHER
  // and the networking threads are niced below it instead (http.nice). With SCHED_FIFO they keep
  // nice 0: the control thread preempts them anyway, and a nice value would only make the REST/WS
  // latency lose against unrelated processes of the machine.
  bool rt = false;
  if (cfg_.control_rt_priority > 0) {
    if (auto st = setThreadFifo(control_thread_.native_handle(), cfg_.control_rt_priority); !st) {
      spdlog::warn("control thread: {} ({}); falling back to normal scheduling with the networking threads at nice {}",
                   st.error().message, st.error().details, cfg_.io_nice);
    } else {
      rt = true;
    }
  }
  realtime_.store(rt);
  spdlog::info("control thread: {}", rt ? "SCHED_FIFO " + std::to_string(cfg_.control_rt_priority) : std::string("SCHED_OTHER"));
  if (!rt) {
    // This thread runs the io_context (HTTP + WebSocket); the auth worker likewise.
    if (auto st = setCurrentThreadNice(cfg_.io_nice); !st) spdlog::warn("io thread: {}", st.error().message);
    net::post(auth_pool_, [n = cfg_.io_nice] {
      if (auto st = setCurrentThreadNice(n); !st) spdlog::warn("auth worker: {}", st.error().message);
    });
  }
  spdlog::info("io thread: {}", currentThreadSchedule());
  ioc_.run();
  shutdownWorkers();
  spdlog::info("bisnavd stopped");
  return 0;
}

void AppImpl::mapsChanged() {
  maps_revision_.fetch_add(1);
  std::lock_guard lk(grid_mu_);
  grid_cache_.clear();
}

void AppImpl::refreshActiveMap() {
  std::string id = maps_.active().value_or("");
  std::lock_guard lk(active_mu_);
  active_map_ = std::move(id);
}

void AppImpl::shutdownWorkers() {
  stopping_.store(true);
  {
    std::lock_guard a(job_mu_);
    workers_stop_ = true;
    plan_cancel_.store(true);
  }
  job_cv_.notify_all();
  if (control_thread_.joinable()) control_thread_.join();
  if (planner_thread_.joinable()) planner_thread_.join();
}

}  // namespace bisnav::detail

namespace bisnav {

Result<std::unique_ptr<App>> App::create(const ServerConfig& cfg) {
  auto sc = loadScenarioFile(cfg.scenario_file);
  if (!sc) return sc.error();
  auto model = VehicleModel::create(sc->vehicle);
  if (!model) return model.error();
  auto world = sim::World::create(sc->world);
  if (!world) return world.error();
  auto auth = http::AuthStore::open(cfg.users_file);
  if (!auth) return auth.error();
  auto clock = std::make_unique<ManualClock>();
  auto backend = makeControlBackend(cfg, *sc, *model, *world, *clock);
  if (!backend) return backend.error();
  if (!spdlog::get("audit")) spdlog::stderr_color_mt("audit");
  return std::unique_ptr<App>(
      new detail::AppImpl(cfg, std::move(*sc), *model, std::move(clock), std::move(*backend), std::move(*auth)));
}

int setPasswordCommand(const ServerConfig& cfg, const std::string& user, const std::string& role_name) {
  const auto role = http::roleFromName(role_name);
  if (!role || !http::isSafeId(user)) {
    std::fprintf(stderr, "bisnavd: bad user '%s' or role '%s' (viewer|operator|admin)\n", user.c_str(), role_name.c_str());
    return 2;
  }
  auto store = http::AuthStore::open(cfg.users_file);
  if (!store) {
    std::fprintf(stderr, "bisnavd: %s\n", store.error().toString().c_str());
    return 1;
  }
  std::string password;
  std::getline(std::cin, password);
  auto hash = http::hashPassword(password);
  if (!hash) {
    std::fprintf(stderr, "bisnavd: %s\n", hash.error().toString().c_str());
    return 1;
  }
  if (auto st = store->putUser({user, *role, *hash}); !st) {
    std::fprintf(stderr, "bisnavd: %s\n", st.error().toString().c_str());
    return 1;
  }
  std::printf("password set for %s (%s) in %s\n", user.c_str(), role_name.c_str(), cfg.users_file.c_str());
  return 0;
}

}  // namespace bisnav
