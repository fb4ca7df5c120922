// Connects to a roachlab Foxglove bridge with Foxglove's own client (@foxglove/ws-protocol over
// the `ws` package), the way Foxglove does, and checks what it serves.
//
// usage: node ws_check.mjs ws://HOST:PORT [--count N]
//   Lists the advertised channels (every roachlab topic with the IDL as an omgidl schema, and the
//   JSON views), subscribes to roach/rigid_body_pose, decodes N messages (default 10) with
//   @foxglove/omgidl-serialization against the schema the bridge advertised, and takes one message
//   of each JSON view (roachlab/view/robot, .../desired_path, .../status). Unsubscribing stops the
//   pose messages. Prints a JSON summary; exits 1 with a message on the first failure.
import WebSocket from "ws";
import ws from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const { FoxgloveClient } = ws;
const url = process.argv[2];
const countArg = process.argv.indexOf("--count");
const wanted = countArg > 0 ? Number(process.argv[countArg + 1]) : 10;
const fail = (msg) => {
  console.error(`ws_check: ${msg}`);
  process.exit(1);
};
setTimeout(() => fail("timed out after 20 s"), 20000).unref();

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const result = { serverInfo: null, channels: 0, poses: [], views: {}, statuses: [] };
const bySub = new Map();
let poseSub = null;
let afterUnsubscribe = 0;
let finishing = false;
const viewTopics = ["roachlab/view/robot", "roachlab/view/desired_path", "roachlab/view/status"];

client.on("error", (e) => fail(`connection error: ${e?.message ?? e}`));
client.on("serverInfo", (info) => { result.serverInfo = info.name; });
client.on("status", (s) => result.statuses.push(s.message));
client.on("advertise", (channels) => {
  result.channels += channels.length;
  for (const ch of channels) {
    if (ch.topic === "roach/rigid_body_pose") {
      if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl" || ch.schemaName !== "roach::RigidBodyPose")
        fail(`roach/rigid_body_pose advertised as ${ch.encoding} / ${ch.schemaEncoding} / ${ch.schemaName}`);
      const reader = new MessageReader(ch.schemaName, parseIDL(ch.schema));
      poseSub = client.subscribe(ch.id);
      bySub.set(poseSub, { kind: "pose", reader });
    } else if (viewTopics.includes(ch.topic)) {
      if (ch.encoding !== "json") fail(`${ch.topic} advertised as ${ch.encoding}`);
      bySub.set(client.subscribe(ch.id), { kind: "view", topic: ch.topic });
    }
  }
  if (poseSub === null) fail("roach/rigid_body_pose is not advertised");
});
client.on("message", ({ subscriptionId, data }) => {
  const sub = bySub.get(subscriptionId);
  if (!sub) {
    if (subscriptionId === poseSub) afterUnsubscribe += 1;
    return;
  }
  if (sub.kind === "pose") {
    const m = sub.reader.readMessage(data);
    result.poses.push({ frame: m.frame_number, x: m.position_m.x, y: m.position_m.y, valid: m.tracking_valid });
    if (result.poses.length === wanted) {
      client.unsubscribe(poseSub);
      bySub.delete(poseSub);
    }
  } else if (!(sub.topic in result.views)) {
    result.views[sub.topic] = JSON.parse(new TextDecoder().decode(data));
  }
  if (!finishing && result.poses.length >= wanted && viewTopics.every((t) => t in result.views)) {
    finishing = true;
    // Give the unsubscribe time to take effect, then check no pose followed it.
    setTimeout(() => {
      if (afterUnsubscribe > 1) fail(`${afterUnsubscribe} pose messages after unsubscribing`);
      client.close();
      const frames = result.poses.map((p) => p.frame);
      if (frames.some((f, i) => i > 0 && f <= frames[i - 1])) fail(`pose frames not increasing: ${frames}`);
      console.log(JSON.stringify(result));
      process.exit(0);
    }, 500);
  }
});
