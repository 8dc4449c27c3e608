import './styles.css';
import { App } from './app';
import { bindUi, setHitsArea } from './ui';

const app = new App();
bindUi(app);
setHitsArea(() => app.hits.seenAreaM2);
document.getElementById('map-list')?.addEventListener('activate', (e) => void app.activateMap((e as CustomEvent<string>).detail));
document.getElementById('viewonly')?.addEventListener('takeover', () => void app.takeControl(true));
// Exposed for the end-to-end tests and field debugging (read-only use).
(window as unknown as { bisnav: App }).bisnav = app;
void app.boot();
