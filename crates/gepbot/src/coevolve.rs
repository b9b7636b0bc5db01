//! Evolution of one co-evolved team-run (beyond the study; Potter & De Jong 1994): one
//! population per role, each recorded as a run of its own (role r of team-run k is run
//! k·R + r, seeded [`role_seed`] of the team-run's seed), the partners every generation was
//! scored with on `/team<k>/partners`, and the team it ends with (each role's last best),
//! scored together, replayed and written on `/team<k>/summary` and the `/team<k>` scene.

use anyhow::anyhow;
use gep_core::coevolution::{Coevolution, Resume, role_seed};
use gep_core::{GenerationRecord, LinkerPrograms, Phenotype};
use gep_runfile::topics::{RunTopic, TeamTopic, team_prefix};
use gep_runfile::{
    BestMessage, GenerationMessage, PartnersMessage, PopulationMessage, RunData, RunFile, Sink,
    SummaryMessage, TeamData, TeamMessage, Time,
};
use gep_sim::continuous::NoiseKey;

use crate::experiment::{Experiment, TeamTask};
use crate::output;
use crate::signals::Stop;
use crate::simulate::{replay_members, write_scene};

/// The run index role `role` of team-run `team` is recorded under.
pub fn role_run(team: usize, role: usize, roles: usize) -> usize {
    team * roles + role
}

/// The recorded runs of team-run `team` (seeded `seed`) and their seeds.
pub fn role_seeds(team: usize, seed: u64, roles: usize) -> Vec<(usize, u64)> {
    (0..roles)
        .map(|r| (role_run(team, r, roles), role_seed(seed, r)))
        .collect()
}

/// The team-run and role of recorded run `run` of a file of `roles` roles.
pub fn team_of(run: usize, roles: usize) -> (usize, usize) {
    (run / roles, run % roles)
}

/// What a co-evolved team-run writes to and reads from: the experiment and its team
/// problem, the sink, the progress bar and the stop request.
pub struct TeamRun<'a, S: Sink> {
    /// The experiment.
    pub exp: &'a Experiment,
    /// Its team problem.
    pub team: &'a TeamTask,
    /// Where the records go.
    pub sink: &'a mut S,
    /// The progress bar.
    pub pb: &'a output::Progress,
    /// Ctrl-C and SIGTERM.
    pub stop: &'a Stop,
}

/// A team-run's progress through its generations.
#[derive(Default)]
struct Track {
    last: Option<Vec<GenerationRecord>>,
    first_success: Vec<Option<(usize, u64)>>,
}

impl Track {
    /// Notes each role's (generation, best, evaluations) of one generation.
    fn note(&mut self, roles: impl ExactSizeIterator<Item = (usize, f64, u64)>, success: f64) {
        self.first_success.resize(roles.len(), None);
        for (f, (generation, best, evaluations)) in self.first_success.iter_mut().zip(roles) {
            if f.is_none() && best >= success {
                *f = Some((generation, evaluations));
            }
        }
    }
}

impl<S: Sink> TeamRun<'_, S> {
    /// Evolves team-run `k` with seed `seed`, going on from `prior` (a resumed file) where it
    /// holds the team-run's populations; the team-run's line in a run's summary.
    pub fn evolve(
        &mut self,
        (k, seed): (usize, u64),
        prior: Option<&RunFile>,
    ) -> anyhow::Result<SummaryMessage> {
        let roles = self.team.roles();
        let genomes = vec![self.exp.genome.clone(); roles];
        let config = self.exp.engine.clone();
        let problem = self.team.clone();
        let choice = self.team.partners();
        let success = self.exp.task.success();
        let mut track = Track::default();
        let mut co = match prior.and_then(|p| recorded(p, k, roles)) {
            Some((team, runs)) => {
                let g = runs[0].population.as_ref().map_or(0, |p| p.generation);
                self.copy(team, &runs, g, success, &mut track)?;
                let from = Resume {
                    generation: g,
                    populations: (runs.iter())
                        .map(|r| r.population.as_ref().map(|p| p.chromosomes.clone()))
                        .collect::<Option<_>>()
                        .unwrap_or_default(),
                    partners: team
                        .partners_at(g)
                        .map_or(Vec::new(), |p| p.chromosomes.clone()),
                };
                let mut co = Coevolution::resumed(genomes, problem, config, seed, choice, from)?;
                // the recorded generation is scored again, and not counted twice
                let mut again = co.step();
                for (r, run) in runs.iter().enumerate() {
                    let computed = run.generations.iter().find(|x| x.generation == g);
                    if let (Some(c), Some(l)) = (computed, again.as_mut()) {
                        co.engine_mut(r).set_computed(c.computed);
                        l[r].computed = c.computed;
                    }
                }
                track.last = again;
                co
            }
            None => Coevolution::new(genomes, problem, config, seed, choice)?,
        };
        let tick = std::time::Instant::now();
        while let Some(records) = co.step() {
            self.generation(k, seed, &records, co.partners())?;
            let roles = records
                .iter()
                .map(|r| (r.generation, r.best, r.evaluations));
            track.note(roles, success);
            let best = records.iter().map(|r| r.best).fold(f64::MIN, f64::max);
            let evaluations: u64 = records.iter().map(|r| r.evaluations).sum();
            let rate = evaluations as f64 / tick.elapsed().as_secs_f64().max(1e-9);
            self.pb.generation(k, records[0].generation, best, rate);
            track.last = Some(records);
            if self.stop.requested() {
                break;
            }
        }
        self.finish(&co, (k, seed), track)
    }

    /// Copies team-run `k`'s recorded generations up to `g` byte for byte, in the order they
    /// were written.
    fn copy(
        &mut self,
        team: &TeamData,
        runs: &[&RunData],
        g: usize,
        success: f64,
        track: &mut Track,
    ) -> anyhow::Result<()> {
        for generation in 0..=g {
            let of = |v: &[(usize, gep_runfile::OwnedMessage)]| -> Vec<gep_runfile::OwnedMessage> {
                v.iter()
                    .filter(|(x, _)| *x == generation)
                    .map(|(_, m)| m.clone())
                    .collect()
            };
            let mut messages = of(&team.verbatim);
            for run in runs {
                messages.extend(of(&run.verbatim));
            }
            for m in messages {
                self.sink.raw(&m.topic, &m.schema, m.log_time, m.data)?;
            }
            self.sink.flush()?;
            let recorded: Vec<(usize, f64, u64)> = (runs.iter())
                .filter_map(|r| r.generations.iter().find(|x| x.generation == generation))
                .map(|m| (m.generation, m.best, m.evaluations))
                .collect();
            track.note(recorded.into_iter(), success);
            for _ in runs {
                self.sink.generation_written();
            }
            self.pb.skip(1);
        }
        Ok(())
    }

    /// Writes one generation: its partners, then each role's statistics and best, in one
    /// chunk.
    fn generation(
        &mut self,
        k: usize,
        seed: u64,
        records: &[GenerationRecord],
        partners: &[gep_core::Chromosome],
    ) -> anyhow::Result<()> {
        let roles = records.len();
        let generation = records[0].generation;
        let t = Time::from_secs(generation as f64);
        let ids: Vec<usize> = (0..roles).map(|r| role_run(k, r, roles)).collect();
        let p = PartnersMessage {
            timestamp: t,
            team: k,
            generation,
            roles: ids.clone(),
            chromosomes: partners.to_vec(),
        };
        self.sink
            .record(&TeamTopic::Partners.of(k), t.nanos(), &p)?;
        for (r, rec) in records.iter().enumerate() {
            let run = ids[r];
            let g = GenerationMessage::of(run, role_seed(seed, r), rec);
            self.sink
                .record(&RunTopic::Evolution.of(run), t.nanos(), &g)?;
            let b = BestMessage::of(run, rec);
            self.sink.record(&RunTopic::Best.of(run), t.nanos(), &b)?;
        }
        self.sink.flush()?;
        for _ in records {
            self.sink.generation_written();
        }
        Ok(())
    }

    /// Writes each role's population and summary, then the team it ends with, scored
    /// together and replayed.
    fn finish(
        &mut self,
        co: &Coevolution<TeamTask>,
        (k, seed): (usize, u64),
        track: Track,
    ) -> anyhow::Result<SummaryMessage> {
        let last = track
            .last
            .ok_or_else(|| anyhow!("team-run {k} produced no generation"))?;
        let roles = last.len();
        let generation = last[0].generation;
        let t = Time::from_secs(generation as f64);
        let genome = &self.exp.genome;
        let linkers = LinkerPrograms::new(genome);
        let express = |c| Phenotype::express(genome, &linkers, c);
        let team: Vec<Phenotype> = last.iter().map(|r| express(&r.best_chromosome)).collect();
        let members: Vec<&Phenotype> = team.iter().collect();
        let key = NoiseKey {
            seed,
            generation: generation as u64,
        };
        let replayed = replay_members(&self.exp.task, &members, key);
        let interrupted = self.stop.requested();
        for (r, rec) in last.iter().enumerate() {
            let run = role_run(k, r, roles);
            let e = co.engine(r);
            let population = PopulationMessage {
                timestamp: t,
                run,
                generation,
                chromosomes: e.population().to_vec(),
                fitness: e.fitness().to_vec(),
                sizes: e.population().iter().map(|c| express(c).size()).collect(),
            };
            self.sink
                .record(&RunTopic::Population.of(run), t.nanos(), &population)?;
            let first = track.first_success.get(r).copied().flatten();
            let summary = SummaryMessage {
                timestamp: t,
                run,
                seed: role_seed(seed, r),
                best: rec.best,
                generations: generation + 1,
                evaluations: rec.evaluations,
                computed: rec.computed,
                first_success: first.map(|f| f.0),
                evaluations_to_success: first.map(|f| f.1),
                tests: Vec::new(),
                gene_use: replayed.member_gene_use.get(r).cloned().unwrap_or_default(),
                interrupted,
            };
            self.sink
                .record(&RunTopic::Summary.of(run), t.nanos(), &summary)?;
        }
        let start = self.exp.engine.generations as f64 + crate::simulate::REPLAY_GAP;
        write_scene(
            self.sink,
            &team_prefix(k),
            &self.exp.task,
            &replayed,
            1000,
            start,
        )?;
        let tests = (self.exp.tests.iter())
            .map(|task| {
                let fitness = task.members_fitness(&members, NoiseKey::default());
                (task.world_name(), fitness)
            })
            .collect::<Vec<_>>();
        let message = TeamMessage {
            timestamp: t,
            team: k,
            seed,
            roles: (0..roles).map(|r| role_run(k, r, roles)).collect(),
            generation,
            chromosomes: last.iter().map(|r| r.best_chromosome.clone()).collect(),
            karva: last.iter().map(|r| r.best_karva.clone()).collect(),
            fitness: replayed.fitness,
            members: replayed.per_start.clone(),
            food: replayed.food,
            interrupted,
        };
        self.sink
            .record(&TeamTopic::Summary.of(k), t.nanos(), &message)?;
        self.sink.flush()?;
        let first = track.first_success.iter().flatten().min().copied();
        Ok(SummaryMessage {
            timestamp: t,
            run: k,
            seed,
            best: replayed.fitness,
            generations: generation + 1,
            evaluations: last.iter().map(|r| r.evaluations).sum(),
            computed: last.iter().map(|r| r.computed).sum(),
            first_success: first.map(|f| f.0),
            // every role evaluated its population up to then
            evaluations_to_success: first.map(|f| f.1 * roles as u64),
            tests,
            gene_use: replayed.gene_use,
            interrupted,
        })
    }
}

/// Team-run `k`'s records in `file` when it can go on from them: every role's last
/// population, of one generation, and that generation's partners.
fn recorded(file: &RunFile, k: usize, roles: usize) -> Option<(&TeamData, Vec<&RunData>)> {
    let team = file.teams.iter().find(|t| t.team == k)?;
    let runs: Vec<&RunData> = (0..roles)
        .map(|r| file.runs.iter().find(|d| d.run == role_run(k, r, roles)))
        .collect::<Option<_>>()?;
    let g = runs[0].population.as_ref()?.generation;
    let same = runs
        .iter()
        .all(|r| r.population.as_ref().is_some_and(|p| p.generation == g));
    (same && team.partners_at(g).is_some()).then_some((team, runs))
}
