/** Shared bridge protocol: WebSocket messages (browser ↔ server) and radio lines (server ↔ robots). */
export * from './messages.ts';
export * from './radio.ts';
export * from './plan-id.ts';
