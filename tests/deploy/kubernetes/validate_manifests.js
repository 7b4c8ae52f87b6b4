// Checks Kubernetes manifests offline: every object against the Kubernetes API schemas of the
// npm kubernetes-models package (types, required fields, formats), then what ties the
// objects of a file together: selectors that match their pods, the targets of autoscalers and
// disruption budgets, the volumes and config maps pods mount. With --fleet, also what the
// fleet promises (docs/fleet.md): planner replicas, gRPC probes, autoscaler, budget, a
// ReadWriteMany store, Redis for planners and trainers.
//
//   node validate_manifests.js [--fleet] FILE.yaml   (exit 0: valid; 1: the problems, listed)
"use strict";
const fs = require("fs");
const yaml = require("js-yaml");

const args = process.argv.slice(2);
const fleet = args.includes("--fleet");
const file = args.filter((a) => a !== "--fleet")[0];
const problems = [];
const problem = (msg) => problems.push(msg);

function modelFor(apiVersion, kind) {
  const path = apiVersion.includes("/") ? apiVersion : `v1`;
  try {
    return require(`kubernetes-models/${path}/${kind}`)[kind];
  } catch (e) {
    return null;
  }
}

const docs = yaml.loadAll(fs.readFileSync(file, "utf8")).filter((d) => d !== null);
if (docs.length === 0) problem(`${file} holds no object`);
for (const [i, doc] of docs.entries()) {
  const where = `object ${i + 1} (${doc.kind} ${doc.metadata && doc.metadata.name})`;
  if (!doc.apiVersion || !doc.kind) {
    problem(`${where}: no apiVersion or kind`);
    continue;
  }
  const Model = modelFor(doc.apiVersion, doc.kind);
  if (Model === null) {
    problem(`${where}: ${doc.apiVersion} ${doc.kind} is not a Kubernetes API type`);
    continue;
  }
  try {
    new Model(doc).validate();
  } catch (e) {
    problem(`${where}: ${e.message}`);
  }
}

const byKind = (kind) => docs.filter((d) => d.kind === kind);
const named = (kind, name) => byKind(kind).find((d) => d.metadata.name === name);
const workloads = docs.filter((d) => ["Deployment", "StatefulSet"].includes(d.kind));
const matches = (selector, labels) =>
  Object.entries(selector || {}).every(([k, v]) => labels && labels[k] === v);
const podLabels = (w) => (w.spec.template.metadata || {}).labels || {};

for (const w of workloads) {
  const name = `${w.kind} ${w.metadata.name}`;
  if (!matches(w.spec.selector.matchLabels, podLabels(w))) {
    problem(`${name}: its selector does not match its pods' labels`);
  }
  const pod = w.spec.template.spec;
  for (const v of pod.volumes || []) {
    if (v.persistentVolumeClaim && !named("PersistentVolumeClaim", v.persistentVolumeClaim.claimName)) {
      problem(`${name}: volume ${v.name} claims ${v.persistentVolumeClaim.claimName}, not in the file`);
    }
    if (v.configMap && !named("ConfigMap", v.configMap.name)) {
      problem(`${name}: volume ${v.name} mounts config map ${v.configMap.name}, not in the file`);
    }
  }
  for (const c of pod.containers) {
    for (const m of c.volumeMounts || []) {
      if (!(pod.volumes || []).some((v) => v.name === m.name)) {
        problem(`${name}: container ${c.name} mounts ${m.name}, which the pod does not have`);
      }
    }
  }
}
for (const s of byKind("Service")) {
  const target = workloads.find((w) => matches(s.spec.selector, podLabels(w)));
  if (!target) {
    problem(`Service ${s.metadata.name}: its selector matches no pods of the file`);
    continue;
  }
  const ports = target.spec.template.spec.containers.flatMap((c) => c.ports || []);
  for (const p of s.spec.ports) {
    const t = p.targetPort === undefined ? p.port : p.targetPort;
    if (!ports.some((q) => q.name === t || q.containerPort === t)) {
      problem(`Service ${s.metadata.name}: target port ${t} is no port of ${target.metadata.name}`);
    }
  }
}
for (const h of byKind("HorizontalPodAutoscaler")) {
  const ref = h.spec.scaleTargetRef;
  if (!named(ref.kind, ref.name)) problem(`HorizontalPodAutoscaler ${h.metadata.name}: no ${ref.kind} ${ref.name}`);
  const target = named(ref.kind, ref.name);
  if (target && h.spec.metrics.some((m) => m.type === "Resource")) {
    for (const c of target.spec.template.spec.containers) {
      const r = (((c.resources || {}).requests) || {});
      if (h.spec.metrics.some((m) => m.resource && r[m.resource.name] === undefined)) {
        problem(`HorizontalPodAutoscaler ${h.metadata.name}: container ${c.name} requests none of what it scales on`);
      }
    }
  }
}
for (const b of byKind("PodDisruptionBudget")) {
  if (!workloads.some((w) => matches(b.spec.selector.matchLabels, podLabels(w)))) {
    problem(`PodDisruptionBudget ${b.metadata.name}: its selector matches no pods of the file`);
  }
}

if (fleet) {
  const planner = named("Deployment", "radsearch-planner");
  const trainer = named("Deployment", "radsearch-trainer");
  const args = (w) => w.spec.template.spec.containers[0].args || [];
  if (!planner || planner.spec.replicas < 2) problem("the planner Deployment must run at least 2 replicas");
  if (!trainer) problem("no trainer Deployment");
  for (const w of [planner, trainer].filter(Boolean)) {
    if (!args(w).includes("--redis")) problem(`${w.metadata.name} is not given --redis`);
    if (!args(w).includes("--metrics-listen")) problem(`${w.metadata.name} serves no metrics`);
    const c = w.spec.template.spec.containers[0];
    if (!c.readinessProbe || !c.readinessProbe.grpc || !c.livenessProbe || !c.livenessProbe.grpc) {
      problem(`${w.metadata.name} needs gRPC readiness and liveness probes`);
    }
  }
  const hpa = byKind("HorizontalPodAutoscaler").find((h) => h.spec.scaleTargetRef.name === "radsearch-planner");
  if (!hpa || hpa.spec.minReplicas < 2) problem("no autoscaler keeping at least 2 planners");
  if (!byKind("PodDisruptionBudget").some((b) => matches(b.spec.selector.matchLabels, planner && podLabels(planner)))) {
    problem("no disruption budget for the planners");
  }
  const store = named("PersistentVolumeClaim", "radsearch-store");
  if (!store || !store.spec.accessModes.includes("ReadWriteMany")) problem("the model store must be ReadWriteMany");
}

if (problems.length > 0) {
  for (const p of problems) console.error(`${file}: ${p}`);
  process.exit(1);
}
console.log(`${file}: ${docs.length} objects valid`);
